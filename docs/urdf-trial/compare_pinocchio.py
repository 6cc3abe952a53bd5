"""Loads every URDF under a folder with symdyn-derive and with Pinocchio, and compares τ at one
random state per file. Not part of CI; Pinocchio is a comparison, never a dependency.

    pip download --no-deps example-robot-data && unzip example_robot_data-*.whl -d erd
    pip install pin
    cargo build --release -p symdyn-derive
    python3 docs/urdf-trial/compare_pinocchio.py erd
"""
import json, subprocess, sys, glob, os
import numpy as np, pinocchio as pin
B = os.path.join(os.path.dirname(__file__), "../../target/release/symdyn-derive")
files = sorted(glob.glob(os.path.join(sys.argv[1], "**/*.urdf"), recursive=True))
rng = np.random.default_rng(0)
for f in files:
    name = os.path.basename(f)
    try:
        ev = subprocess.run([B, "eval", f, "--q", "0", "--json"], capture_output=True, text=True)
        if ev.returncode != 0 and "joints" not in ev.stderr:
            print(f"SKIP {name}: refused"); continue
        st = json.loads(subprocess.run([B, "stats", "--json", f], capture_output=True, text=True).stdout)
        n = st["dof"]
        q, qd, qdd = (rng.uniform(-1, 1, n) for _ in range(3))
        arg = lambda v: ",".join(f"{x:.17g}" for x in v)
        out = subprocess.run([B, "eval", f, "--q", arg(q), "--qd", arg(qd), "--qdd", arg(qdd), "--json"], capture_output=True, text=True)
        e = json.loads(out.stdout)
        try:
            model = pin.buildModelFromUrdf(f, mimic=True)
        except TypeError:
            model = pin.buildModelFromUrdf(f)
        data = model.createData()
        names = e["joint_names"]
        pq = pin.neutral(model); pv = np.zeros(model.nv); pa = np.zeros(model.nv)
        for j, jn in enumerate(names):
            jid = model.getJointId(jn)
            jm = model.joints[jid]
            if jm.nq == 2:
                pq[jm.idx_q:jm.idx_q+2] = [np.cos(q[j]), np.sin(q[j])]
            else:
                pq[jm.idx_q] = q[j]
            pv[jm.idx_v] = qd[j]; pa[jm.idx_v] = qdd[j]
        if model.nv != n:
            print(f"DIFF {name}: pinocchio nv={model.nv}, symdyn dof={n}"); continue
        tau = pin.rnea(model, data, pq, pv, pa)
        ours = np.zeros(model.nv)
        for j, jn in enumerate(names):
            ours[model.joints[model.getJointId(jn)].idx_v] = e["tau"][j]
        err = np.max(np.abs(tau - ours)) / max(1e-300, np.max(np.abs(tau)))
        print(f"{'OK  ' if err < 1e-10 else 'BAD '} {name}: dof {n}, rel err {err:.1e}")
    except Exception as ex:
        print(f"ERR  {name}: {str(ex)[:150]}")
