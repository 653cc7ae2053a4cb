"""The OC4 DeepCwind lines under prescribed surge in MoorDyn: the reference side of
`sim/reference/compare_mooring.sh`.

The same system as `moorsim mooring` (docs/oc4.md): three 835.5 m chains of 20
segments each, EA 753.6 MN, 113.35 kg/m, diameter 76.6 mm, the OpenFAST MoorDyn
coefficients (Cd 2.0 / 0.4, Ca 0.8 / 0.25, critical internal damping, seabed 3e6 Pa/m
and 3e5 Pa s/m), 200 m of water; the fairleads move together by A sin(2 pi t / T) in
surge. MoorDyn 2.7 integrates with RK2 at dtM (default 1 ms) after its own static
initialisation. Writes t,T1,T2,T3 (fairlead tensions, N) at the output step and
prints the wall time of the whole run (initialisation included).

    python moordyn_surge.py OUT.csv [--duration 200] [--dt 0.05] [--dtm 0.001]
"""

import argparse
import math
import os
import tempfile
import time

import moordyn

ANCHORS = [(418.8, 725.383, -200.0), (-837.6, 0.0, -200.0), (418.8, -725.383, -200.0)]
FAIRLEADS = [(20.434, 35.393, -14.0), (-40.868, 0.0, -14.0), (20.434, -35.393, -14.0)]


def input_file(dtm, segments, length):
    points = "\n".join(
        f"{i + 1} Fixed {x} {y} {z} 0 0 0 0" for i, (x, y, z) in enumerate(ANCHORS)
    ) + "\n" + "\n".join(
        f"{i + 4} Coupled {x} {y} {z} 0 0 0 0" for i, (x, y, z) in enumerate(FAIRLEADS)
    )
    lines = "\n".join(f"{i + 1} chain {i + 1} {i + 4} {length} {segments} -" for i in range(3))
    return f"""--------------------- MoorDyn Input File ------------------------------------
OC4 DeepCwind lines under prescribed surge (moorfarm reference)
----------------------- LINE TYPES ------------------------------------------
TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx
(name) (m) (kg/m) (N) (N-s/-) (-) (-) (-) (-) (-)
chain 0.0766 113.35 7.536E8 -1.0 0 2.0 0.8 0.4 0.25
---------------------- POINTS -----------------------------------------------
ID Attachment X Y Z Mass Volume CdA Ca
(-) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)
{points}
---------------------- LINES ------------------------------------------------
ID LineType AttachA AttachB UnstrLen NumSegs Outputs
(-) (-) (-) (-) (m) (-) (-)
{lines}
---------------------- OPTIONS ----------------------------------------------
0 writeLog
{dtm} dtM
RK2 tScheme
3.0e6 kbot
3.0e5 cbot
200 WtrDpth
1025 rho
9.80665 g
1.0 dtIC
60.0 TmaxIC
4.0 CdScaleIC
0.001 threshIC
------------------------- OUTPUTS -------------------------------------------
FairTen1
FairTen2
FairTen3
--------------------- need this line ----------------------------------------
"""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("out")
    parser.add_argument("--duration", type=float, default=200.0)
    parser.add_argument("--dt", type=float, default=0.05)
    parser.add_argument("--dtm", type=float, default=0.001)
    parser.add_argument("--amplitude", type=float, default=5.0)
    parser.add_argument("--period", type=float, default=10.0)
    parser.add_argument("--segments", type=int, default=20)
    parser.add_argument("--length", type=float, default=835.5)
    a = parser.parse_args()
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as work:
        path = os.path.join(work, "lines.txt")
        with open(path, "w") as f:
            f.write(input_file(a.dtm, a.segments, a.length))
        system = moordyn.Create(path)
        moordyn.SetVerbosity(system, moordyn.LEVEL_ERR)
        w = 2.0 * math.pi / a.period

        def state(t):
            dx, vx = a.amplitude * math.sin(w * t), a.amplitude * w * math.cos(w * t)
            x = [c for (fx, fy, fz) in FAIRLEADS for c in (fx + dx, fy, fz)]
            v = [c for _ in FAIRLEADS for c in (vx, 0.0, 0.0)]
            return x, v

        x, v = state(0.0)
        moordyn.Init(system, x, v)
        lines = [moordyn.GetLine(system, i + 1) for i in range(3)]
        rows = [(0.0, [moordyn.GetLineFairTen(l) for l in lines])]
        steps = round(a.duration / a.dt)
        for k in range(steps):
            t = k * a.dt
            x, v = state(t + a.dt)
            moordyn.Step(system, x, v, t, a.dt)
            rows.append((t + a.dt, [moordyn.GetLineFairTen(l) for l in lines]))
        moordyn.Close(system)
    wall = time.perf_counter() - start
    with open(a.out, "w") as f:
        f.write("t,T1,T2,T3\n")
        for t, ten in rows:
            f.write(f"{t:.4f},{ten[0]:.3f},{ten[1]:.3f},{ten[2]:.3f}\n")
    print(f"moordyn {moordyn.__version__ if hasattr(moordyn, '__version__') else ''}: "
          f"{a.duration:.1f} s simulated in {wall:.3f} s wall time (dtM {a.dtm} s, RK2)")


if __name__ == "__main__":
    main()
