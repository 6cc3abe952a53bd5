//! The longest dependency chain of a robot's τ, M, g and Y, in cycles of a simple latency model
//! (4 a product or sum, 40 for a sine or cosine from a joint angle, negations free), before any
//! fusion into multiply-adds. Set against a function's measured time it tells latency-bound from
//! throughput-bound: `cargo run --release -p symdyn-derive --example critical_path -- FILE`.

use symdyn_derive::__private::{derive, Id, Node};
use symdyn_derive::load;

const OP: u32 = 4;
const TRIG: u32 = 40;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: critical_path ROBOT_FILE")?;
    let d = derive(&load(std::path::Path::new(&path))?);
    let g = &d.graph;
    // Nodes are stored after their operands, so one forward pass finds every node's latency.
    let mut ready = vec![0u32; g.len()];
    for k in 0..g.len() {
        let id = Id::from_index(k);
        let operands = g.operands(id).map(|o| ready[o.index()]).max().unwrap_or(0);
        ready[k] = match g.node(id) {
            Node::Const(_) | Node::Var(_) => 0,
            Node::Neg(_) => operands,
            Node::Sin(_) | Node::Cos(_) => operands + TRIG,
            Node::Add(..) | Node::Mul(..) => operands + OP,
        };
    }
    let longest = |ids: &[Id]| ids.iter().map(|i| ready[i.index()]).max().unwrap_or(0);
    let flat = |m: &[Vec<Id>]| m.iter().flatten().copied().collect::<Vec<Id>>();
    println!("{path}: longest dependency chain, cycles");
    println!("  τ {}", longest(&d.tau));
    println!("  M {}", longest(&flat(&d.mass)));
    println!("  g {}", longest(&d.gravity));
    println!("  Y {}", longest(&flat(&d.regressor)));
    Ok(())
}
