use symdyn_derive::*;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let model = load(std::path::Path::new(&path)).unwrap();
    let d = derive(&model);
    let g = &d.graph;
    // latency: mul 4, add 4, sin/cos 40 (from q), neg 0
    let n = g.len();
    let mut lat = vec![0u32; n];
    for k in 0..n {
        let id = Id::from_index(k);
        let ops: Vec<Id> = g.operands(id).collect();
        let m = ops.iter().map(|o| lat[o.index()]).max().unwrap_or(0);
        lat[k] = match g.node(id) {
            Node::Const(_) | Node::Var(_) => 0,
            Node::Neg(_) => m,
            Node::Sin(_) | Node::Cos(_) => 40,
            Node::Add(..) => m + 4,
            Node::Mul(..) => m + 4,
        };
    }
    let report = |name: &str, ids: Vec<Id>| {
        let mx = ids.iter().map(|i| lat[i.index()]).max().unwrap();
        println!("{name}: critical path {mx} cycles (4/op, 40 sincos)");
    };
    report("tau", d.tau.clone());
    report("M", d.mass.iter().flatten().copied().collect());
    report("g", d.gravity.clone());
    report("Y", d.regressor.iter().flatten().copied().collect());
    for (i, row) in d.mass.iter().enumerate() {
        let v: Vec<u32> = row.iter().map(|x| lat[x.index()]).collect();
        println!("  M row {i}: {v:?}");
    }
    let v: Vec<u32> = d.tau.iter().map(|x| lat[x.index()]).collect();
    println!("  tau: {v:?}");
}
