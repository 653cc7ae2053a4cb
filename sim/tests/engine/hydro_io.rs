//! OC4 hull hydrostatics, WAMIT and GDF round trips, and the `moorsim hydro`/`mesh` CLI.

use sim::bem::gdf::{read_gdf, write_gdf};
use sim::bem::hydrostatics::{Hydrostatics, MassModel};
use sim::bem::mesh::hemisphere;
use sim::bem::oc4::{DEFAULT_PANEL_SIZE_M, oc4_hull, oc4_lid};
use sim::bem::wamit;
use sim::environment::Environment;
use sim::math::Vec3;

/// Six significant digits are printed: the round trip must agree to that.
const PRINTED_REL: f64 = 1e-6;

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("moorfarm-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn oc4_hull_hydrostatics_match_the_columns_and_the_published_values() {
    let env = Environment::default();
    let h = Hydrostatics::of(&oc4_hull(DEFAULT_PANEL_SIZE_M), &env, Vec3::zeros());
    // Columns only, exact circles (docs/bem.md §4): V = 13,556.8 m³, z_B = −13.153 m,
    // A_wp = 372.48 m², C33 = 3.745e6 N/m, C55 (buoyancy) = −3.40e8 N·m/rad.
    assert!((h.volume_m3 - 13_556.8).abs() < 0.1, "{}", h.volume_m3);
    let spread = h
        .volume_estimates_m3
        .iter()
        .fold(0.0_f64, |a, v| a.max((v - h.volume_m3).abs()));
    assert!(
        spread < 1e-6 * h.volume_m3,
        "volume estimates disagree by {spread}"
    );
    assert!((h.centre_of_buoyancy_m.z + 13.153).abs() < 1e-3);
    assert!((h.waterplane_area_m2 - 372.48).abs() < 0.01);
    assert!((h.restoring_buoyancy[(2, 2)] / 3.745e6 - 1.0).abs() < 1e-3);
    assert!((h.restoring_buoyancy[(4, 4)] / -3.40e8 - 1.0).abs() < 5e-3);
    // Against the published full-platform values the slender members are missing:
    // 360 m³ of pontoons/braces (2.6 %) and ≈ 7.6 m² of brace waterplane (2.0 %).
    let v_deficit = 1.0 - h.volume_m3 / 13_917.0;
    assert!((0.02..0.03).contains(&v_deficit), "{v_deficit}");
    let c33_deficit = 1.0 - h.restoring_buoyancy[(2, 2)] / 3.836e6;
    assert!((0.015..0.03).contains(&c33_deficit), "{c33_deficit}");
    // With the platform mass and CM of docs/oc4.md the gravity term −m g z_G is
    // +1.779e9 N·m/rad (docs/bem.md §4).
    let mass = MassModel {
        mass_kg: 1.3473e7,
        cog_m: Vec3::new(0.0, 0.0, -13.46),
    };
    let total = h.restoring_total(&mass, &env);
    assert!(((total[(4, 4)] - h.restoring_buoyancy[(4, 4)]) / 1.779e9 - 1.0).abs() < 1e-3);
}

#[test]
fn oc4_mesh_and_lid_lie_below_the_free_surface_with_outward_normals() {
    let hull = oc4_hull(DEFAULT_PANEL_SIZE_M);
    assert!(
        hull.panels
            .iter()
            .all(|p| p.vertices.iter().all(|v| v.z <= 1e-12))
    );
    // Outward normals ⇒ positive volume from every estimate (checked above) and the
    // keel discs face down.
    assert!(
        hull.panels
            .iter()
            .filter(|p| (p.centroid.z + 20.0).abs() < 1e-9)
            .all(|p| p.normal.z < -0.999)
    );
    let lid = oc4_lid(DEFAULT_PANEL_SIZE_M);
    assert!(
        lid.panels
            .iter()
            .all(|p| p.normal.z < -0.999 && p.centroid.z < 0.0)
    );
}

#[test]
fn wamit_files_round_trip_to_the_printed_digits() {
    let env = Environment::default();
    let hull = hemisphere(1.0, 6, 24);
    let db = sim::bem::database::compute(
        &hull,
        None,
        &env,
        f64::INFINITY,
        &[0.8, 1.6, 2.4],
        &[0.0, 0.5],
    )
    .unwrap();
    let dir = temp_dir("wamit");
    wamit::write(&db, &dir, "hemi").unwrap();
    let back = wamit::read(&dir, "hemi", env.water_density_kg_m3, env.gravity_m_s2).unwrap();
    assert_eq!(back.omegas.len(), 3);
    assert_eq!(back.headings_rad.len(), 2);
    let close = |a: f64, b: f64, scale: f64| {
        (a - b).abs() <= PRINTED_REL * a.abs().max(b.abs()) + 1e-12 * scale
    };
    for k in 0..3 {
        assert!((back.omegas[k] / db.omegas[k] - 1.0).abs() < PRINTED_REL);
        let (sa, sb) = (db.added_mass[k].amax(), db.damping[k].amax());
        for i in 0..6 {
            for j in 0..6 {
                assert!(close(
                    back.added_mass[k][(i, j)],
                    db.added_mass[k][(i, j)],
                    sa
                ));
                assert!(close(back.damping[k][(i, j)], db.damping[k][(i, j)], sb));
            }
        }
        for h in 0..2 {
            for i in 0..6 {
                let (a, b) = (back.excitation[k][h][i], db.excitation[k][h][i]);
                assert!(
                    (a - b).norm() <= 2.0 * PRINTED_REL * b.norm() + 1e-9,
                    "{a} vs {b}"
                );
            }
        }
    }
    for i in 0..6 {
        for j in 0..6 {
            assert!(close(
                back.added_mass_inf[(i, j)],
                db.added_mass_inf[(i, j)],
                db.added_mass_inf.amax()
            ));
            assert!(close(
                back.restoring[(i, j)],
                db.restoring[(i, j)],
                db.restoring.amax()
            ));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn gdf_round_trip_keeps_every_panel() {
    let hull = oc4_hull(6.0);
    let dir = temp_dir("gdf");
    let path = dir.join("oc4.gdf");
    write_gdf(&hull, &path, "test", 9.80665).unwrap();
    let back = read_gdf(&path).unwrap();
    assert_eq!(back.len(), hull.len());
    for (a, b) in back.panels.iter().zip(&hull.panels) {
        assert!((a.centroid - b.centroid).norm() < 1e-8);
        assert!((a.normal - b.normal).norm() < 1e-8);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn hydro_cli_writes_the_three_wamit_files() {
    let dir = temp_dir("hydro-cli");
    let out = super::run_ok(
        super::moorsim_cmd()
            .args([
                "hydro",
                "--panel-size",
                "6",
                "--omega",
                "0.4:0.8:0.4",
                "--headings",
                "0,30",
            ])
            .arg("--out")
            .arg(&dir),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("panels") && stdout.contains("volume"),
        "{stdout}"
    );
    let db = wamit::read(&dir, "oc4", 1025.0, 9.80665).unwrap();
    assert_eq!(db.omegas.len(), 2);
    assert_eq!(db.headings_rad.len(), 2);
    assert!(db.added_mass[0][(2, 2)] > 0.0 && db.damping[1][(0, 0)] > 0.0);
    // Bad input is refused with a reason.
    let bad = super::moorsim_cmd()
        .args(["hydro", "--omega", "2:1:0.1", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--omega"));
    std::fs::remove_dir_all(&dir).ok();
}
