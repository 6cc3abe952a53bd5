//! `symdyn sweep`: a scenario over a grid of varied keys, in parallel (rayon), rows written as
//! points finish, one slice of the grid per `--shard`, and `sweep merge` to join the slices.

use std::collections::BinaryHeap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use rayon::prelude::*;
use symdyn::simulation::run_scenario;
use symdyn::simulation::sweep::{header, point_scenario, row, Grid, Vary};
use symdyn::simulation::ControllerKind;
use symdyn::simulation::Metrics;

/// `symdyn sweep SCENARIO --vary .. --out DIR`, or `symdyn sweep merge DIR... --out DIR`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    #[command(flatten)]
    run: SweepRun,
}

#[derive(clap::Subcommand)]
pub enum SweepCommand {
    /// Join the shards of a sweep run with `--shard i/n` into one sweep.csv and its heat maps.
    Merge {
        /// The shards' folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(clap::Args)]
pub struct SweepRun {
    /// The scenario file.
    #[arg(required = true)]
    scenario: Option<PathBuf>,
    /// key=start:stop:step (stop included) or key=a,b,c; repeat for a grid.
    #[arg(long)]
    vary: Vec<String>,
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// i/n: run only the points with index ≡ i (mod n), 0-based.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    /// Run only this controller.
    #[arg(long, value_enum)]
    controller: Option<ControllerKind>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// `symdyn sweep`: a run of the grid, or `merge`.
pub fn run(args: SweepArgs, strict: bool) -> anyhow::Result<()> {
    let run = match args.merge {
        Some(SweepCommand::Merge { dirs, out }) => return merge(&dirs, &out),
        None => args.run,
    };
    // clap requires both when there is no subcommand.
    let (Some(scenario), Some(out)) = (run.scenario, run.out) else {
        bail!("sweep needs a scenario and --out DIR");
    };
    sweep(&SweepOptions {
        scenario: &scenario,
        vary: &run.vary,
        out: &out,
        shard: run.shard,
        controller: run.controller,
        quiet: run.quiet,
        strict,
    })
}

/// A sweep's run, resolved: the scenario and folder given, `--strict` from the top level.
struct SweepOptions<'a> {
    pub scenario: &'a Path,
    pub vary: &'a [String],
    pub out: &'a Path,
    /// (i, n): run the points with index ≡ i (mod n).
    pub shard: Option<(usize, usize)>,
    pub controller: Option<ControllerKind>,
    pub quiet: bool,
    pub strict: bool,
}

/// `i/n` with 0 ≤ i < n.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("`{s}` is not i/n (e.g. 0/4)"))?;
    let (i, n): (usize, usize) = (
        i.parse()
            .map_err(|_| format!("`{i}` is not a shard index"))?,
        n.parse()
            .map_err(|_| format!("`{n}` is not a shard count"))?,
    );
    if n == 0 || i >= n {
        return Err(format!(
            "shard {i}/{n}: the index is 0-based and below the count"
        ));
    }
    Ok((i, n))
}

fn run_point(o: &SweepOptions, text: &str, grid: &Grid, i: usize) -> anyhow::Result<Vec<Metrics>> {
    let mut s = point_scenario(o.scenario, text, grid, i)?;
    s.strict |= o.strict;
    let outcomes = run_scenario(&s, o.controller, &mut |_, _, _| {})
        .with_context(|| format!("grid point {i} ({:?})", grid.point(i)))?;
    Ok(outcomes.into_iter().map(|x| x.metrics).collect())
}

fn sweep(o: &SweepOptions) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(o.scenario)
        .with_context(|| format!("reading {}", o.scenario.display()))?;
    let keys = o
        .vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<Result<Vec<_>, _>>()?;
    if keys.is_empty() {
        bail!("give at least one --vary key=start:stop:step");
    }
    let grid = Grid { keys };
    // The first point checks every key against the scenario before any work is done.
    let joints = point_scenario(o.scenario, &text, &grid, 0)?
        .trajectory
        .len();
    let (shard, count) = o.shard.unwrap_or((0, 1));
    let points = (shard..grid.len()).step_by(count);
    let total = points.len();
    std::fs::create_dir_all(o.out).with_context(|| format!("creating {}", o.out.display()))?;
    let path = o.out.join("sweep.csv");
    let mut w =
        csv::Writer::from_path(&path).with_context(|| format!("writing {}", path.display()))?;
    w.write_record(header(&grid, joints))?;
    let bar = if !o.quiet && std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(total as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let start = std::time::Instant::now();
    // Chunks of a few points per thread: rows go out in point order as each chunk finishes,
    // so memory stays flat in the number of points.
    let chunk = 16 * rayon::current_num_threads();
    let indices: Vec<usize> = points.collect();
    for part in indices.chunks(chunk) {
        let results: Vec<(usize, anyhow::Result<Vec<Metrics>>)> = part
            .par_iter()
            .map(|&i| (i, run_point(o, &text, &grid, i)))
            .collect();
        for (i, r) in results {
            for m in r? {
                w.write_record(row(i, &grid.point(i), &m))?;
            }
            bar.inc(1);
        }
        w.flush()?;
    }
    bar.finish_and_clear();
    drop(w);
    let secs = start.elapsed().as_secs_f64();
    let maps = crate::sweep_maps::write_heatmaps(
        &path,
        &grid.keys.iter().map(|k| k.key.clone()).collect::<Vec<_>>(),
        o.out,
    )?;
    println!(
        "{total} points of {} in {secs:.2} s ({:.1} points/s on {} threads); wrote {}{}",
        grid.len(),
        total as f64 / secs,
        rayon::current_num_threads(),
        path.display(),
        if maps > 0 {
            format!(" and {maps} heat maps")
        } else {
            String::new()
        }
    );
    Ok(())
}

/// One shard's next row, ordered by point (then shard) for the merge's heap.
struct Next {
    point: usize,
    shard: usize,
    record: csv::StringRecord,
}

impl PartialEq for Next {
    fn eq(&self, o: &Self) -> bool {
        (self.point, self.shard) == (o.point, o.shard)
    }
}
impl Eq for Next {}
impl PartialOrd for Next {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Next {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        // Reversed: BinaryHeap is a max-heap.
        (o.point, o.shard).cmp(&(self.point, self.shard))
    }
}

fn next_row(
    r: &mut csv::Reader<std::fs::File>,
    shard: usize,
    file: &Path,
) -> anyhow::Result<Option<Next>> {
    let mut record = csv::StringRecord::new();
    if !r.read_record(&mut record)? {
        return Ok(None);
    }
    let line = record.position().map_or(0, |p| p.line());
    let point = record
        .get(0)
        .and_then(|p| p.parse().ok())
        .with_context(|| format!("{}:{line}: column `point` is not an index", file.display()))?;
    Ok(Some(Next {
        point,
        shard,
        record,
    }))
}

/// Joins the `sweep.csv` of each folder into `out/sweep.csv`, in point order (each shard's
/// file is in point order, so this is a streaming k-way merge), and draws the heat maps.
pub fn merge(dirs: &[PathBuf], out: &Path) -> anyhow::Result<()> {
    if dirs.is_empty() {
        bail!("sweep merge needs the shards' folders: symdyn sweep merge DIR... --out DIR");
    }
    let mut readers = Vec::new();
    let mut head: Option<csv::StringRecord> = None;
    for d in dirs {
        let file = d.join("sweep.csv");
        let mut r =
            csv::Reader::from_path(&file).with_context(|| format!("reading {}", file.display()))?;
        let h = r.headers()?.clone();
        match &head {
            None => head = Some(h),
            Some(first) if *first != h => bail!(
                "{}: its columns differ from {}'s: shards of one sweep have the same keys and robot",
                file.display(),
                dirs[0].join("sweep.csv").display()
            ),
            _ => {}
        }
        readers.push((r, file));
    }
    let head = head.expect("at least one folder");
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let path = out.join("sweep.csv");
    let mut w = csv::Writer::from_path(&path)?;
    w.write_record(&head)?;
    let mut heap = BinaryHeap::new();
    for (k, (r, file)) in readers.iter_mut().enumerate() {
        if let Some(n) = next_row(r, k, file)? {
            heap.push(n);
        }
    }
    let mut rows = 0usize;
    while let Some(n) = heap.pop() {
        w.write_record(&n.record)?;
        rows += 1;
        let (r, file) = &mut readers[n.shard];
        if let Some(next) = next_row(r, n.shard, file)? {
            heap.push(next);
        }
    }
    w.flush()?;
    drop(w);
    let keys: Vec<String> = head
        .iter()
        .skip(1)
        .take_while(|h| *h != "controller")
        .map(str::to_owned)
        .collect();
    let maps = crate::sweep_maps::write_heatmaps(&path, &keys, out)?;
    println!(
        "merged {rows} rows from {} folders into {} ({maps} heat maps)",
        dirs.len(),
        path.display()
    );
    Ok(())
}
