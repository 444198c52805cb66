"""Reference numbers from BicycleParameters 1.5.2 for whipple's tests (tests/data/bicycleparameters/).

Run in a throw-away virtual environment:
    python3 -m venv /tmp/bp && /tmp/bp/bin/pip install bicycleparameters==1.5.2
    /tmp/bp/bin/pip download --no-deps --no-binary :all: bicycleparameters==1.5.2 -d /tmp/bpsrc
    (unpack the sdist) ; /tmp/bp/bin/python make_reference.py <sdist>/data > reference.toml
"""
import sys, io, contextlib
import numpy as np
import bicycleparameters as bp
from bicycleparameters.bicycle import benchmark_par_to_canonical
from uncertainties import nominal_value, std_dev

data = sys.argv[1]
bikes = ["Balanceassistv1", "Benchmark", "Browser", "Browserins", "Crescendo", "Fisher",
         "Pista", "Rigid", "Silver", "Tms", "Yellow", "Yellowrev"]
riders = [("Jason", "Browser"), ("Jason", "Rigid"), ("Jason", "Balanceassistv1")]
speeds = [float(v) for v in range(11)]

def r(x):
    return repr(float(nominal_value(x)))

def matrices(par):
    p = {k: nominal_value(v) for k, v in par.items()}
    with np.errstate(all="ignore"):
        M, C1, K0, K2 = benchmark_par_to_canonical(p)
    return M, C1, K0, K2

def mat(A):
    return "[[" + ", ".join(r(x) for x in A[0]) + "], [" + ", ".join(r(x) for x in A[1]) + "]]"

def eigs(M, C1, K0, K2, g):
    out = []
    for v in speeds:
        Minv = np.linalg.inv(np.array(M, dtype=float))
        K = g * np.array(K0, dtype=float) + v * v * np.array(K2, dtype=float)
        C = v * np.array(C1, dtype=float)
        A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ C]])
        ev = np.linalg.eigvals(A)
        out.append(sorted(ev, key=lambda z: (round(z.real, 9), z.imag)))
    return out

print("# BicycleParameters 1.5.2 (PyPI), for whipple's tests: written by make_reference.py beside this")
print("# file, with numpy", np.__version__, "- canonical matrices of bicycleparameters.bicycle.")
print("# benchmark_par_to_canonical on the nominal values of each Bicycle(name).parameters['Benchmark'],")
print("# numpy's eigenvalues of the 4x4 state matrix at v = 0..10 m/s (re, im pairs), and for the riders")
print("# the parameters after Bicycle.add_rider(rider) (inertia.combine_bike_rider), nominal and std_dev.")
for name in bikes:
    with contextlib.redirect_stdout(io.StringIO()):
        b = bp.Bicycle(name, pathToData=data)
    par = b.parameters["Benchmark"]
    print(f"\n[bicycles.{name}]")
    try:
        M, C1, K0, K2 = matrices(par)
        if not np.all(np.isfinite(np.array(K2, dtype=float))):
            raise ValueError("non-finite")
    except Exception as e:  # Tms: rR = 0 gives IRyy/rR = 0/0 in BicycleParameters
        print(f"# canonical matrices not finite in BicycleParameters ({type(e).__name__ if not isinstance(e, ValueError) else 'IRyy/rR = 0/0'})")
        continue
    for k, A in zip(["M", "C1", "K0", "K2"], [M, C1, K0, K2]):
        print(f"{k} = {mat(A)}")
    g = nominal_value(par["g"])
    print("eigenvalues = [")
    for row in eigs(M, C1, K0, K2, g):
        print("  [" + ", ".join(f"{float(z.real)!r}, {float(z.imag)!r}" for z in row) + "],")
    print("]")
for rider, name in riders:
    with contextlib.redirect_stdout(io.StringIO()):
        b = bp.Bicycle(name, pathToData=data)
        b.add_rider(rider)
    par = b.parameters["Benchmark"]
    print(f"\n[riders.{rider}{name}]")
    print(f'bike = "{name}"')
    for k in ["mB", "xB", "zB", "IBxx", "IBxz", "IByy", "IBzz"]:
        print(f"{k} = [{r(par[k])}, {float(std_dev(par[k]))!r}]")
    M, C1, K0, K2 = matrices(par)
    for k, A in zip(["M", "C1", "K0", "K2"], [M, C1, K0, K2]):
        print(f"{k} = {mat(A)}")
