"""Capytaine's side of `sim/reference/compare_bem.sh`: the same `.gdf` hull, the same
frequencies, six rigid-body radiation problems and one diffraction problem (heading 0)
per frequency, direct method, deep water, no lid; writes the added mass, damping and
excitation magnitude per frequency as JSON (SI units, about the origin).

    python sim/reference/capytaine_oc4.py MESH.gdf OUT.json --omega 0.5,1.0,1.5
"""

import argparse
import json

import capytaine as cpt
import numpy as np
from capytaine.bem.airy_waves import froude_krylov_force

RHO = 1025.0  # water density [kg/m³], as moorsim's default environment
G = 9.80665  # gravity [m/s²]


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("mesh")
    p.add_argument("out")
    p.add_argument("--omega", default="0.5,1.0,1.5")
    a = p.parse_args()
    omegas = [float(w) for w in a.omega.split(",")]
    mesh = cpt.load_mesh(a.mesh, file_format="gdf")
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)))
    solver = cpt.BEMSolver(method="direct")
    dofs = list(body.dofs)
    out = []
    for omega in omegas:
        common = dict(body=body, omega=omega, water_depth=np.inf, rho=RHO, g=G)
        radiation = [solver.solve(cpt.RadiationProblem(radiating_dof=d, **common)) for d in dofs]
        diffraction = solver.solve(cpt.DiffractionProblem(wave_direction=0.0, **common))
        added = [[r.added_masses[d] for d in dofs] for r in radiation]
        damping = [[r.radiation_dampings[d] for d in dofs] for r in radiation]
        fk = froude_krylov_force(diffraction.problem)
        excitation = [abs(diffraction.forces[d] + fk[d]) for d in dofs]
        # rows: the force's DOF, columns: the radiating one (A_jk)
        out.append(
            {
                "omega": omega,
                "added_mass": np.array(added).T.tolist(),
                "damping": np.array(damping).T.tolist(),
                "excitation": excitation,
            }
        )
    with open(a.out, "w") as f:
        json.dump({"panels": mesh.nb_faces, "frequencies": out}, f)


if __name__ == "__main__":
    main()
