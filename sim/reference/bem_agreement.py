"""How far moorsim's WAMIT files (OUT/oc4.1, oc4.3, non-dimensional with ρ, g and
length 1) agree with Capytaine's JSON from capytaine_oc4.py: per frequency, the
relative difference of the surge, heave and pitch added mass, damping and
excitation magnitude.

    python sim/reference/bem_agreement.py OUT_DIR CAPYTAINE.json
"""

import json
import math
import sys

RHO = 1025.0
G = 9.80665


def main() -> None:
    out_dir, capy_path = sys.argv[1], sys.argv[2]
    capy = json.load(open(capy_path))["frequencies"]
    added, damping, excitation = {}, {}, {}
    for line in open(f"{out_dir}/oc4.1"):
        per, i, j, a, *b = line.split()
        per = float(per)
        if per <= 0:
            continue  # the ω = 0 and ω = ∞ limits
        omega = round(2 * math.pi / per, 6)
        added[(omega, int(i) - 1, int(j) - 1)] = float(a) * RHO
        damping[(omega, int(i) - 1, int(j) - 1)] = float(b[0]) * RHO * omega
    for line in open(f"{out_dir}/oc4.3"):
        per, beta, i, mod, *_ = line.split()
        omega = round(2 * math.pi / float(per), 6)
        if abs(float(beta)) < 1e-9:
            excitation[(omega, int(i) - 1)] = float(mod) * RHO * G
    for f in capy:
        omega = round(f["omega"], 6)
        parts = []
        for name, ours, theirs in (("A", added, f["added_mass"]), ("B", damping, f["damping"])):
            for i in (0, 2, 4):
                a, b = ours.get((omega, i, i), 0.0), theirs[i][i]
                parts.append(f"{name}{i + 1}{i + 1} {100 * (a / b - 1):+.2f} %")
        for i in (0, 2, 4):
            a, b = excitation.get((omega, i), 0.0), f["excitation"][i]
            parts.append(f"|X{i + 1}| {100 * (a / b - 1):+.2f} %")
        print(f"ω = {omega} rad/s, moorsim against Capytaine: " + ", ".join(parts))

if __name__ == "__main__":
    main()
