"""C code of CasADi's functions of one robot, as MPC users generate it (run with casadi 3.8):
`python generate_casadi.py DIR ROBOT` reads DIR/{rnea,crba,aba}.casadi (export_casadi.cpp) and
writes DIR/ROBOT.c with τ, M, g (τ at v = a = 0), the forward dynamics by CasADi's ABA and by a
symbolic LDLᵀ of M, each `ROBOT_<function>` in CasADi's C API, with common subexpressions
eliminated (the functions' `cse` option). Prints each function's `n_instructions` as JSON lines."""
import json
import sys

import casadi as ca

d, robot = sys.argv[1], sys.argv[2]
rnea, crba, aba = (ca.Function.load(f"{d}/{n}.casadi") for n in ("rnea", "crba", "aba"))
n = rnea.size1_in(0)
q, v, a = ca.SX.sym("q", n), ca.SX.sym("v", n), ca.SX.sym("a", n)
zero = ca.SX.zeros(n)
mass = crba(q)
# M is symmetric; casadi-kin-dyn may return its upper triangle only, as Pinocchio's crba does.
mass = ca.triu(mass) + ca.triu(mass, False).T
bias = rnea(q, v, zero)
# The symbolic LDLᵀ of M, then the solve: what casadi-kin-dyn users write for q̈ = M⁻¹(τ − h).
D, LT, p = ca.ldl(mass)
fd_ldl = ca.ldl_solve(a - bias, D, LT, p)
# Called on SX symbols, the SX functions are inlined: each function below is one SX graph, its
# common subexpressions eliminated (`cse`).
outputs = {
    "inverse_dynamics": ([q, v, a], rnea(q, v, a)),
    "mass_matrix": ([q], mass),
    "gravity": ([q], rnea(q, zero, zero)),
    "forward_dynamics": ([q, v, a], aba(q, v, a)),
    "forward_dynamics_ldl": ([q, v, a], fd_ldl),
}
cg = ca.CodeGenerator(f"{robot}.c", {"with_header": True})
for name, (args, out) in outputs.items():
    f = ca.Function(f"{robot}_{name}", args, [out], {"cse": True})
    cg.add(f)
    print(json.dumps({"robot": robot, "fn": name, "n_instructions": f.n_instructions()}))
cg.generate(f"{d}/")
