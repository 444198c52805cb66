#!/usr/bin/env python
"""Nonlinear Whipple bicycle (Meijaard et al. 2007 benchmark parameters) in
Moore's (2012) formulation, derived with sympy.physics.mechanics.KanesMethod,
lambdified with numpy, checked against Basu-Mandal et al. (2007) Table 1 and
timed (one RHS evaluation; 10 s DOP853 simulations).

The structure follows sympy's physics/mechanics/tests/test_kane3.py::test_bicycle
(frames -> points -> angular/linear velocities -> constraints -> inertia/bodies
-> KanesMethod(..., constraint_solver="CRAMER") -> numerical substitution).
That test uses an Autolev-port coordinate set; here the coordinates are
Moore's (as in PyDy's examples/bicycle/whipple.py):

  q1, q2 : rear contact point x, y in N      q3 : yaw (about N.z, z down)
  q4     : roll (about A.x)                  q5 : pitch (about B.y; C.z = steer axis)
  q6     : rear wheel angle (rel. to C)      q7 : steer (about C.z)
  q8     : front wheel angle (rel. to E)     u_i = q_i' for i = 3..8
  independent speeds: u4 (roll), u6 (rear wheel), u7 (steer)
  dependent speeds  : u3 (yaw), u5 (pitch), u8 (front wheel)

Two numerically equivalent variants are built and timed:
  S: KanesMethod with u_dependent/velocity_constraints, the constraints
     eliminated symbolically (CRAMER, as in the sympy test); lambdify
     kane.mass_matrix (6x6: 3 reduced dynamic rows + 3 constraint-derivative
     rows) and kane.forcing; one 6x6 solve per call.
  N: KanesMethod over all six speeds (no constraints given to sympy);
     lambdify M (6x6), f, B(q) (velocity-constraint Jacobian) and Bdot*u; the
     constraints are eliminated numerically (3x3 solves) in each call.
With --lu, variant S uses sympy's default LU constraint solver instead of
CRAMER (its double-precision evaluation is inaccurate, see RESULTS.md).

Run (in a virtual environment with sympy, numpy and scipy: python3 -m venv /tmp/venv &&
/tmp/venv/bin/pip install sympy numpy scipy): /tmp/venv/bin/python benches/python/whipple_sympy.py
"""
import math
import os
import sys
import time
import timeit

import numpy as np
import scipy
import sympy as sm
import sympy.physics.mechanics as me
from scipy.integrate import solve_ivp

me.Vector.simp = False
USE_LU = '--lu' in sys.argv
T0 = time.perf_counter()

# --------------------------------------------------------------------------
# Symbols
# --------------------------------------------------------------------------
t = me.dynamicsymbols._t
q1, q2, q3, q4, q5, q6, q7, q8 = me.dynamicsymbols('q1:9')
u3, u4, u5, u6, u7, u8 = me.dynamicsymbols('u3:9')

rf, rr, d1, d2, d3, l1, l2, l3, l4, g = sm.symbols(
    'rf rr d1 d2 d3 l1 l2 l3 l4 g')
mc, md, me_, mf = sm.symbols('mc md me mf')
# benchmark-frame inertia components (rear frame B, front frame H) and wheels
IBxx, IByy, IBzz, IBxz = sm.symbols('IBxx IByy IBzz IBxz')
IHxx, IHyy, IHzz, IHxz = sm.symbols('IHxx IHyy IHzz IHxz')
IRxx, IRyy, IFxx, IFyy = sm.symbols('IRxx IRyy IFxx IFyy')
lam = sm.symbols('lam')

# --------------------------------------------------------------------------
# Frames (z axes point down, gravity is +g A.z)
# --------------------------------------------------------------------------
N = me.ReferenceFrame('N')
A = N.orientnew('A', 'Axis', (q3, N.z))   # yaw
B = A.orientnew('B', 'Axis', (q4, A.x))   # roll
C = B.orientnew('C', 'Axis', (q5, B.y))   # pitch: rear frame, C.z = steer axis
E = C.orientnew('E', 'Axis', (q7, C.z))   # steer: front frame
D = me.ReferenceFrame('D')                 # rear wheel (orientation ignorable)
F = me.ReferenceFrame('F')                 # front wheel (orientation ignorable)
# frames in which the benchmark inertia tensors are given (fixed in C and E,
# tilted back by the steer axis tilt lam), cf. TempFrame/TempFork in test_kane3
Cb = C.orientnew('Cb', 'Axis', (-lam, C.y))
Eb = E.orientnew('Eb', 'Axis', (-lam, E.y))

A.set_ang_vel(N, u3 * N.z)
B.set_ang_vel(A, u4 * A.x)
C.set_ang_vel(B, u5 * B.y)
D.set_ang_vel(C, u6 * C.y)
E.set_ang_vel(C, u7 * C.z)
F.set_ang_vel(E, u8 * E.y)

# --------------------------------------------------------------------------
# Points
# --------------------------------------------------------------------------
dn = me.Point('dn')                           # rear contact (on the wheel)
do = dn.locatenew('do', -rr * B.z)            # rear wheel centre
co = do.locatenew('co', l1 * C.x + l2 * C.z)  # rear frame mass centre
ce = do.locatenew('ce', d1 * C.x)             # steer axis point
fo = ce.locatenew('fo', d2 * E.z + d3 * E.x)  # front wheel centre
eo = fo.locatenew('eo', l3 * E.x + l4 * E.z)  # front frame mass centre
fn = fo.locatenew('fn', rf * E.y.cross(A.z).cross(E.y).normalize())  # front contact

holonomic = fn.pos_from(dn).dot(A.z)   # front wheel touches the ground

dn.set_vel(N, 0)                 # rear wheel rolls without slip
do.v2pt_theory(dn, N, D)
co.v2pt_theory(do, N, C)
ce.v2pt_theory(do, N, C)
fo.v2pt_theory(ce, N, E)
eo.v2pt_theory(fo, N, E)
fn.v2pt_theory(fo, N, F)

# front wheel rolls without slip; the A.z row is the time derivative of the
# holonomic constraint
nonholonomic = [fn.vel(N).dot(A.x), fn.vel(N).dot(A.y), fn.vel(N).dot(A.z)]

# rear contact path: velocity of the geometric contact point do + rr*B.z
v_contact = do.vel(N) + rr * B.z.dt(N)
q1d_expr = sm.trigsimp(v_contact.dot(N.x))
q2d_expr = sm.trigsimp(v_contact.dot(N.y))

kinematical = [q1.diff(t) - q1d_expr, q2.diff(t) - q2d_expr,
               q3.diff(t) - u3, q4.diff(t) - u4, q5.diff(t) - u5,
               q6.diff(t) - u6, q7.diff(t) - u7, q8.diff(t) - u8]

# --------------------------------------------------------------------------
# Bodies and loads (gravity only; all input torques zero)
# --------------------------------------------------------------------------
Ic = me.inertia(Cb, IBxx, IByy, IBzz, 0, 0, IBxz)
Ie = me.inertia(Eb, IHxx, IHyy, IHzz, 0, 0, IHxz)
Id = me.inertia(C, IRxx, IRyy, IRxx)
If = me.inertia(E, IFxx, IFyy, IFxx)
bodies = [me.RigidBody('rear_frame', co, C, mc, (Ic, co)),
          me.RigidBody('rear_wheel', do, D, md, (Id, do)),
          me.RigidBody('front_frame', eo, E, me_, (Ie, eo)),
          me.RigidBody('front_wheel', fo, F, mf, (If, fo))]
loads = [(co, mc * g * A.z), (do, md * g * A.z),
         (eo, me_ * g * A.z), (fo, mf * g * A.z)]
T1 = time.perf_counter()

# Variant S: constrained KanesMethod, symbolic elimination (as test_kane3)
kaneS = me.KanesMethod(N, q_ind=[q1, q2, q3, q4, q6, q7, q8], u_ind=[u4, u6, u7],
                       kd_eqs=kinematical, q_dependent=[q5],
                       configuration_constraints=[holonomic],
                       u_dependent=[u3, u5, u8],
                       velocity_constraints=nonholonomic,
                       constraint_solver='LU' if USE_LU else 'CRAMER')
kaneS.kanes_equations(bodies, loads)
T2 = time.perf_counter()
# Variant N: all six speeds, constraints handled numerically
kaneN = me.KanesMethod(N, q_ind=[q1, q2, q3, q4, q5, q6, q7, q8],
                       u_ind=[u3, u4, u5, u6, u7, u8], kd_eqs=kinematical)
kaneN.kanes_equations(bodies, loads)
T3 = time.perf_counter()
print(f'sympy {sm.__version__}, numpy {np.__version__}, scipy {scipy.__version__}, '
      f'python {sys.version.split()[0]}')
print(f'frames/points/velocities/constraints: {T1 - T0:.2f} s; KanesMethod + '
      f'kanes_equations: S ({"LU" if USE_LU else "CRAMER"}) {T2 - T1:.2f} s, '
      f'N {T3 - T2:.2f} s')

# --------------------------------------------------------------------------
# Benchmark parameters (Meijaard et al. 2007) -> Moore (2012) parameters
# --------------------------------------------------------------------------
bp = dict(w=1.02, c=0.08, lam=math.pi / 10, g=9.81,
          rR=0.3, mR=2.0, IRxx=0.0603, IRyy=0.12,
          xB=0.3, zB=-0.9, mB=85.0, IBxx=9.2, IByy=11.0, IBzz=2.8, IBxz=2.4,
          xH=0.9, zH=-0.7, mH=4.0, IHxx=0.05892, IHyy=0.06, IHzz=0.00708,
          IHxz=-0.00756,
          rF=0.35, mF=3.0, IFxx=0.1405, IFyy=0.28)
cl, sl = math.cos(bp['lam']), math.sin(bp['lam'])
mp = {}
mp['rf'], mp['rr'] = bp['rF'], bp['rR']
mp['d1'] = cl * (bp['c'] + bp['w'] - bp['rR'] * math.tan(bp['lam']))
mp['d3'] = -cl * (bp['c'] - bp['rF'] * math.tan(bp['lam']))
mp['d2'] = (bp['rR'] + mp['d1'] * sl - bp['rF'] + mp['d3'] * sl) / cl
# mass centres: benchmark (x forward, z down) offsets from the wheel centres,
# projected on C.x/C.z (E.x/E.z) = rotated by lam
xr, zr = bp['xB'], bp['zB'] + bp['rR']
mp['l1'], mp['l2'] = xr * cl - zr * sl, xr * sl + zr * cl
xf, zf = bp['xH'] - bp['w'], bp['zH'] + bp['rF']
mp['l3'], mp['l4'] = xf * cl - zf * sl, xf * sl + zf * cl
mp['mc'], mp['md'], mp['me'], mp['mf'] = bp['mB'], bp['mR'], bp['mH'], bp['mF']

syms = {s.name: s for s in (rf, rr, d1, d2, d3, l1, l2, l3, l4, g, mc, md,
                            me_, mf, IBxx, IByy, IBzz, IBxz, IHxx, IHyy, IHzz,
                            IHxz, IRxx, IRyy, IFxx, IFyy, lam)}
val_dict = {syms[k]: v for k, v in mp.items()}
val_dict.update({syms[k]: bp[k] for k in ('IBxx', 'IByy', 'IBzz', 'IBxz',
                                          'IHxx', 'IHyy', 'IHzz', 'IHxz',
                                          'IRxx', 'IRyy', 'IFxx', 'IFyy',
                                          'lam', 'g')})
Icm = Ic.to_matrix(C).xreplace(val_dict)
Iem = Ie.to_matrix(E).xreplace(val_dict)
print('Moore parameters:', {k: round(v, 12) for k, v in mp.items()})
print(f'  inertia in C/E: ic11={float(Icm[0,0]):.12f} ic33={float(Icm[2,2]):.12f} '
      f'ic31={float(Icm[2,0]):.12f} ie11={float(Iem[0,0]):.12f} '
      f'ie33={float(Iem[2,2]):.12f} ie31={float(Iem[2,0]):.12f}')

# --------------------------------------------------------------------------
# Numerical functions
# --------------------------------------------------------------------------
qs = [q1, q2, q3, q4, q5, q6, q7, q8]
us = [u3, u4, u5, u6, u7, u8]
IND = [1, 3, 4]   # positions of u4, u6, u7 in us
DEP = [0, 2, 5]   # positions of u3, u5, u8 in us
Q = sm.symbols('Q1:9')
U = sm.symbols('U3:9')
to_plain = dict(zip(qs + us, Q + U))
solve = np.linalg.solve


def num(expr):
    return expr.xreplace(val_dict).xreplace(to_plain)


def describe(name, e):
    print(f'  {name}: shape {e.shape}, count_ops {sm.count_ops(e)}, '
          f'depends on {sorted(map(str, e.free_symbols))}')


T4 = time.perf_counter()
kdd = kaneN.kindiffdict()
qdotn = num(sm.Matrix([kdd[qi.diff(t)] for qi in qs]))
Bn = num(sm.Matrix(nonholonomic).jacobian(us))                   # B(q) u = 0
holn = num(holonomic)
hol_f = sm.lambdify([Q], holn, 'math')
describe('qdot', qdotn)
describe('B (velocity constraints)', Bn)
# Variant S: kane.u order is [u4, u6, u7, u3, u5, u8]
assert list(kaneS.u) == [u4, u6, u7, u3, u5, u8]
MSn = num(kaneS.mass_matrix)
FSn = num(kaneS.forcing.xreplace(kaneS.kindiffdict()))
print('Variant S (symbolic elimination, lambdify kane.mass_matrix / kane.forcing):')
describe('kane.mass_matrix', MSn)
describe('kane.forcing', FSn)
# Variant N: kane.u order is us
assert list(kaneN.u) == us
MNn = num(kaneN.mass_matrix)
FNn = num(kaneN.forcing.xreplace(kdd))
Bdun = num((sm.Matrix(nonholonomic).jacobian(us).diff(t) * sm.Matrix(us)).xreplace(kdd))
print('Variant N (numerical elimination):')
describe('kane.mass_matrix', MNn)
describe('kane.forcing', FNn)
describe('Bdot*u', Bdun)
T5 = time.perf_counter()
print(f'parameter substitution: {T5 - T4:.2f} s')


def build(module):
    """Lambdify (cse=True) and return the evaluators and RHS functions.
    module='numpy': the standard lambdify(..., 'numpy') of the matrices, called
    with ndarrays.  module='math': same expressions lambdified as a flat list
    with the math module, called with Python floats (q.tolist()), result packed
    with np.array -- the fastest plain-Python evaluation found."""
    t0 = time.perf_counter()
    if module == 'numpy':
        Bl = sm.lambdify([Q], Bn, 'numpy', cse=True)
        Sl = sm.lambdify([Q, U], (MSn, FSn.T, qdotn.T), 'numpy', cse=True)
        Nl = sm.lambdify([Q, U], (MNn, FNn.T, Bdun.T, qdotn.T), 'numpy', cse=True)

        B_f = Bl

        def S_f(q, u):
            M, f, qd = Sl(q, u)
            return M, f[0], qd[0]

        def N_f(q, u):
            M, f, bdu, qd = Nl(q, u)
            return M, f[0], bdu[0], qd[0]
    else:
        Bl = sm.lambdify([Q], list(Bn), 'math', cse=True)
        Sl = sm.lambdify([Q, U], list(MSn) + list(FSn) + list(qdotn), 'math', cse=True)
        Nl = sm.lambdify([Q, U], list(MNn) + list(FNn) + list(Bdun) + list(qdotn),
                         'math', cse=True)

        def B_f(q):
            return np.array(Bl(q.tolist())).reshape(3, 6)

        def S_f(q, u):
            a = np.array(Sl(q.tolist(), u.tolist()))
            return a[:36].reshape(6, 6), a[36:42], a[42:50]

        def N_f(q, u):
            a = np.array(Nl(q.tolist(), u.tolist()))
            return a[:36].reshape(6, 6), a[36:42], a[42:45], a[45:53]

    def dependent_speeds(q, ui):
        Bv = B_f(q)
        return solve(Bv[:, DEP], -Bv[:, IND] @ ui)

    def udotS(q, u):
        """S: M, f eval + 6x6 solve -> [u3'..u8']."""
        Mv, fv, qd = S_f(q, u)
        ud = solve(Mv, fv)            # kane.u order [u4', u6', u7', u3', u5', u8']
        out = np.empty(6)
        out[IND], out[DEP] = ud[:3], ud[3:]
        return out

    def rhsS11(t, x):
        """S, x = [q1..q8, u4, u6, u7]; dependent speeds solved from B(q) u = 0
        each call, lambdified kane.mass_matrix/forcing, 6x6 solve."""
        q = x[:8]
        ui = x[8:]
        Bv = B_f(q)
        u = np.empty(6)
        u[IND] = ui
        u[DEP] = solve(Bv[:, DEP], -Bv[:, IND] @ ui)
        Mv, fv, qd = S_f(q, u)
        return np.concatenate((qd, solve(Mv, fv)[:3]))

    def rhsS14(t, x):
        """S, x = [q1..q8, u3..u8]; all speeds integrated (PyDy style); the
        constraint-derivative rows keep the dependent speeds consistent."""
        q, u = x[:8], x[8:]
        Mv, fv, qd = S_f(q, u)
        ud = solve(Mv, fv)
        out = np.empty(14)
        out[:8] = qd
        out[8 + np.array(IND)] = ud[:3]
        out[8 + np.array(DEP)] = ud[3:]
        return out

    def rhsN11(t, x):
        """N, x = [q1..q8, u4, u6, u7]. Ars = -B_dep^-1 B_ind; u_dep = Ars u_ind;
        u_dep' = Ars u_ind' + b (b = -B_dep^-1 Bdot u); reduced Kane equations
        (M_i + Ars^T M_d) u' = f_i + Ars^T f_d; 3x3 solve."""
        q = x[:8]
        ui = x[8:]
        Bv = B_f(q)
        Bd = Bv[:, DEP]
        Ars = -solve(Bd, Bv[:, IND])
        u = np.empty(6)
        u[IND] = ui
        u[DEP] = Ars @ ui
        Mv, fv, bdu, qd = N_f(q, u)
        b = -solve(Bd, bdu)
        Mr = Mv[IND] + Ars.T @ Mv[DEP]            # 3x6
        fr_ = fv[IND] + Ars.T @ fv[DEP]
        Md = Mr[:, DEP]
        return np.concatenate((qd, solve(Mr[:, IND] + Md @ Ars, fr_ - Md @ b)))

    def udotN(q, u):
        """N: all six accelerations [u3'..u8'] from the 6x6 system
        [reduced Kane rows; B] u' = [reduced forcing; -Bdot u]."""
        Bv = B_f(q)
        Ars = -solve(Bv[:, DEP], Bv[:, IND])
        Mv, fv, bdu, qd = N_f(q, u)
        Mr = Mv[IND] + Ars.T @ Mv[DEP]
        fr_ = fv[IND] + Ars.T @ fv[DEP]
        return solve(np.vstack((Mr, Bv)), np.concatenate((fr_, -bdu))), qd

    def rhsN14(t, x):
        """N, x = [q1..q8, u3..u8]; all speeds integrated (PyDy style)."""
        ud, qd = udotN(x[:8], x[8:])
        return np.concatenate((qd, ud))

    print(f'  lambdify (cse=True), module {module!r}: {time.perf_counter() - t0:.2f} s')
    return dict(B_f=B_f, S_f=S_f, N_f=N_f, dependent_speeds=dependent_speeds,
                udotS=udotS, udotN=lambda q, u: udotN(q, u)[0], rhsS11=rhsS11,
                rhsS14=rhsS14, rhsN11=rhsN11, rhsN14=rhsN14)


fns = {m: build(m) for m in ('numpy', 'math')}
T6 = time.perf_counter()
print(f'total derivation + code generation: {T6 - T0:.2f} s')

# --------------------------------------------------------------------------
# Check: Basu-Mandal et al. 2007, Table 1
# --------------------------------------------------------------------------
q_b = np.array([0.0, -0.17447337661787718, 0.0, 0.6206670416476966,
                0.3300446174593725, 0.0, -0.2311385135743, 0.0])
ui_b = np.array([-0.6068425835418, -8.912989661489, -0.4859824687093])
ud_b_given = np.array([-0.7830033527065, 0.0119185528069, -8.0133620584155])
u_b = np.empty(6)
u_b[IND], u_b[DEP] = ui_b, ud_b_given
x11_b = np.concatenate((q_b, ui_b))
x14_b = np.concatenate((q_b, u_b))
# Basu order [x,y,z,theta,psi,phi,psif,betar,betaf]
basu_qdd = dict(x=-0.5041626315047, y=-0.3449706619454, z=-1.4604528332980,
                theta=0.8353281706379, psi=-7.8555281128244,
                phi=0.1205543897884, psif=-4.6198904039403,
                betar=1.8472554144217, betaf=2.4548072904550)
# theta=-q3, psi=pi/2-q4, phi=pi+lam-q5, betar=-q6, psif=-q7, betaf=-q8
expected = np.array([-basu_qdd['theta'], -basu_qdd['psi'], -basu_qdd['phi'],
                     -basu_qdd['betar'], -basu_qdd['psif'], -basu_qdd['betaf']])
# rear contact: q1 = -rR sin(theta)cos(psi) - x, q2 = y - rR cos(theta)cos(psi)
th, ps, xs, ys = me.dynamicsymbols('th ps xs ys')
bsub = {th.diff(t, 2): basu_qdd['theta'], ps.diff(t, 2): basu_qdd['psi'],
        xs.diff(t, 2): basu_qdd['x'], ys.diff(t, 2): basu_qdd['y'],
        th.diff(t): 0.7830033527065, ps.diff(t): 0.6068425835418,
        th: 0.0, ps: 0.9501292851472}
q12dd_basu = np.array([
    float((-bp['rR'] * sm.sin(th) * sm.cos(ps) - xs).diff(t, 2).subs(bsub)),
    float((ys - bp['rR'] * sm.cos(th) * sm.cos(ps)).diff(t, 2).subs(bsub))])
q12dd = sm.Matrix([q1d_expr, q2d_expr]).diff(t).xreplace(kdd)
fz = fns['numpy']
print('\nCheck vs Basu-Mandal et al. 2007 Table 1:')
print("  q1', q2' =", q1d_expr, ',', q2d_expr)
print('  holonomic residual at the state: %.1e' % hol_f(q_b))
print('  dependent speeds from B(q) u = 0 minus Basu values:',
      fz['dependent_speeds'](q_b, ui_b) - ud_b_given)
maxdiffs = {}
for var in ('S', 'N'):
    udot = fz['udot' + var](q_b, u_b)
    sub = {**dict(zip(qs, q_b)), **dict(zip(us, u_b)),
           **{ui.diff(t): v for ui, v in zip(us, udot)}, rr: bp['rR']}
    q12dd_ours = np.array([float(e) for e in q12dd.xreplace(sub)])
    print(f'  variant {var}: name  ours               expected           diff')
    for n_, a_, b_ in zip(["u3'", "u4'", "u5'", "u6'", "u7'", "u8'", "q1''", "q2''"],
                          np.concatenate((udot, q12dd_ours)),
                          np.concatenate((expected, q12dd_basu))):
        print(f'             {n_:5s} {a_:+.13f}  {b_:+.13f}  {a_ - b_:+.2e}')
    du = np.max(np.abs(udot - expected))
    maxdiffs[var] = du
    print(f"    max |diff| u3'..u8': {du:.2e}; incl. q1'', q2'': "
          f"{max(du, np.max(np.abs(q12dd_ours - q12dd_basu))):.2e}")
ref11 = fz['rhsN11'](0, x11_b)
ref14 = fz['rhsN14'](0, x14_b)
for m in ('numpy', 'math'):
    for k, x, ref in (('rhsS11', x11_b, ref11), ('rhsN11', x11_b, ref11),
                      ('rhsS14', x14_b, ref14), ('rhsN14', x14_b, ref14)):
        d = np.max(np.abs(fns[m][k](0, x) - ref))
        print(f'  {m:5s} {k} vs numpy rhsN{k[-2:]}: max |diff| {d:.1e}')
        if not (USE_LU and k[3] == 'S'):
            assert d < 1e-10
assert maxdiffs['N'] < 1e-10, 'variant N does not reproduce Basu-Mandal'
if USE_LU:
    sys.exit(0)
assert maxdiffs['S'] < 1e-10, 'variant S does not reproduce Basu-Mandal'


# --------------------------------------------------------------------------
# Timing (a): one RHS evaluation
# --------------------------------------------------------------------------
def timing(stmt, number, repeat=7):
    r = np.array(timeit.repeat(stmt, number=number, repeat=repeat)) / number
    return r.min(), np.median(r)


print('\nTiming (a): per call, best / median of 7 repeats; load average %.2f %.2f %.2f'
      % os.getloadavg())
for m in ('numpy', 'math'):
    f_ = fns[m]
    for label, stmt, n in (
            ('B(q) eval (3x6)', lambda: f_['B_f'](q_b), 5000),
            ('S: M(6x6), f, qdot eval', lambda: f_['S_f'](q_b, u_b), 2000),
            ('S: M, f eval + 6x6 solve', lambda: f_['udotS'](q_b, u_b), 2000),
            ('S: rhsS11 full RHS (11 states)', lambda: f_['rhsS11'](0.0, x11_b), 2000),
            ('S: rhsS14 full RHS (14 states)', lambda: f_['rhsS14'](0.0, x14_b), 2000),
            ('N: M, f, Bdot*u, qdot eval', lambda: f_['N_f'](q_b, u_b), 2000),
            ('N: rhsN11 full RHS (11 states)', lambda: f_['rhsN11'](0.0, x11_b), 2000),
            ('N: rhsN14 full RHS (14 states)', lambda: f_['rhsN14'](0.0, x14_b), 2000)):
        b_, m_ = timing(stmt, n)
        print(f'  [{m:5s}] {label:32s} best {b_ * 1e6:8.2f} us   median {m_ * 1e6:8.2f} us')

# --------------------------------------------------------------------------
# Timing (b): 10 s simulation, seed's case
# --------------------------------------------------------------------------
v = 4.6
# upright, straight: roll = steer = 0; pitch from the holonomic constraint
# (Moore's C.z is the steer axis, so upright pitch is q5 = lam; Newton to be safe)
q0 = np.zeros(8)
q0[4] = bp['lam']
for _ in range(10):
    h = hol_f(q0)
    qp = q0.copy()
    qp[4] += 1e-7
    q0[4] -= h / ((hol_f(qp) - h) / 1e-7)
ui0 = np.array([0.5, -v / bp['rR'], 0.0])
u0 = np.empty(6)
u0[IND], u0[DEP] = ui0, fz['dependent_speeds'](q0, ui0)
print(f'\nSeed case: q5 = {q0[4]!r} (lam = {bp["lam"]!r}), holonomic residual '
      f'{hol_f(q0):.1e}; u3..u8 = {u0} (-v/rF = {-v / bp["rF"]!r})')
t_eval = np.linspace(0.0, 10.0, 1001)
x11_0 = np.concatenate((q0, ui0))
x14_0 = np.concatenate((q0, u0))


def sim(f, x0, tol):
    return solve_ivp(f, (0.0, 10.0), x0, method='DOP853', rtol=tol, atol=tol,
                     t_eval=t_eval)


print('Timing (b): 10 s DOP853 simulation, t_eval every 0.01 s; load average '
      '%.2f %.2f %.2f' % os.getloadavg())
final = {}
for m, k, x0, rep in (('numpy', 'rhsS11', x11_0, 5), ('numpy', 'rhsN11', x11_0, 5),
                      ('numpy', 'rhsS14', x14_0, 3), ('numpy', 'rhsN14', x14_0, 3),
                      ('math', 'rhsS11', x11_0, 5), ('math', 'rhsN11', x11_0, 5)):
    f = fns[m][k]
    for tol in (1e-12, 1e-9):
        sol = sim(f, x0, tol)
        assert sol.success, sol.message
        times = np.array(timeit.repeat(lambda: sim(f, x0, tol), number=1, repeat=rep))
        qf = sol.y[:8, -1]
        nh = (np.max(np.abs(fz['B_f'](qf) @ sol.y[8:, -1]))
              if k.endswith('14') else 0.0)
        final[(m, k, tol)] = sol
        print(f'  [{m:5s}] {k} tol={tol:.0e}: best {times.min() * 1e3:7.1f} ms  median '
              f'{np.median(times) * 1e3:7.1f} ms (of {rep})  nfev {sol.nfev:5d} '
              f'({times.min() / sol.nfev * 1e6:5.1f} us/nfev)  roll(10) {qf[3]:+.12f} '
              f'steer(10) {qf[6]:+.12f}  holonomic {hol_f(qf):+.1e}  |B u| {nh:.1e}')
print('  load average after: %.2f %.2f %.2f' % os.getloadavg())
s = final[('numpy', 'rhsN11', 1e-12)]
print('  N11 1e-12 at t=10: q1..q8 =', np.array2string(s.y[:8, -1], precision=12))
print('                     u4, u6, u7 =', np.array2string(s.y[8:, -1], precision=12))
print('  roll  at t = 0, 1, ..., 10 s:', np.array2string(s.y[3, ::100], precision=8))
print('  steer at t = 0, 1, ..., 10 s:', np.array2string(s.y[6, ::100], precision=8))
for tol in (1e-12, 1e-9):
    d = max(np.max(np.abs(sol_.y[:8] - s.y[:8]))
            for key, sol_ in final.items() if key[2] == tol)
    print(f'  max |q(any variant, tol {tol:.0e}) - q(N11, 1e-12)| over t_eval: {d:.1e}')
