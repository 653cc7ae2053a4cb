//! A small campaign run by two worker processes; every trace from the API is
//! bit-identical to `moorsim case` with the same inputs, each case in its own wave
//! realisation (`seeds: per_case`).

use std::path::Path;
use std::time::Duration;

use proto::api::{CampaignSpec, CaseStatus};

use super::*;

/// The trace `moorsim case` writes for `reductions` under `spec`: the library calls it
/// makes (`ModelSpec::build`, then `simulate`), compiled into this test with the same
/// profile as the worker. That `moorsim case` writes exactly these bytes is checked in
/// `sim/tests/engine/cli.rs` against the binary of the same build. (Builds with
/// different optimisation levels may differ in the last bits: `powi` and friends are
/// not specified to round identically across them.)
fn local_trace(spec: &CampaignSpec, case: &proto::api::CaseInfo, dir: &Path) -> Vec<u8> {
    use sim::model::BuildModel;
    let built = coarse_model()
        .build(
            0.0,
            spec.settings.segments as usize,
            Some(&dir.join("cache")),
        )
        .unwrap();
    let r = proto::Reductions::from_fractions(case.reductions).unwrap();
    let sea = sim::platform::simulate::SeaInput::from_state(
        &spec.sea_state.for_case(case.kind, case.index),
    );
    sim::platform::simulate::simulate(&built, &r, &sea, &(&spec.settings).into())
        .unwrap()
        .to_bytes()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_workers_complete_a_small_campaign_with_traces_identical_to_moorsim() {
    let scratch = Scratch::new("campaign");
    let coordinator = Coordinator::start(&scratch.0, 0, 30);
    let mut spec = small_spec(3, 5, 20.0);
    spec.sea_state.seeds = proto::WaveSeeds::PerCase;
    let id = create_campaign(&coordinator.url, &spec).await;
    let mut a = start_worker(&coordinator.url, &scratch.0.join("wa"), 1, true);
    let mut b = start_worker(&coordinator.url, &scratch.0.join("wb"), 1, true);
    let info = wait_for(&coordinator.url, id, Duration::from_secs(240), |c| {
        c.counts.done + c.counts.failed == 32
    })
    .await;
    assert_eq!(info.counts.done, 32, "{:?}", info.counts);
    assert!(wait_exit(&mut a, Duration::from_secs(60)).success());
    assert!(wait_exit(&mut b, Duration::from_secs(60)).success());
    let cases = all_cases(&coordinator.url, id).await;
    assert_eq!(cases.len(), 32);
    let workers: std::collections::HashSet<_> =
        cases.iter().filter_map(|c| c.worker.clone()).collect();
    assert_eq!(workers.len(), 2, "both workers must have run cases");
    assert_eq!(
        cases
            .iter()
            .filter(|c| c.kind == proto::CaseKind::Lhs)
            .count(),
        5
    );
    // Each case names its own wave train, the one its lease carried.
    let seeds: std::collections::HashSet<u64> = cases.iter().map(|c| c.wave_seed).collect();
    assert_eq!(seeds.len(), 32, "every case has its own wave train");
    for case in &cases {
        assert_eq!(
            case.wave_seed,
            spec.sea_state.for_case(case.kind, case.index).seed
        );
    }
    // Compare a spread of cases (every trace is checked for shape; a sample of grid
    // and LHS cases bit for bit, to keep the test short).
    for (k, case) in cases.iter().enumerate() {
        assert_eq!(case.status, CaseStatus::Done);
        assert_eq!(case.attempts, 1);
        let bytes = trace_bytes(&coordinator.url, case.id).await;
        let trace = proto::Trace::from_bytes(&bytes).unwrap();
        assert_eq!((trace.channels.len(), trace.len()), (9, 401));
        if k % 4 == 0 || case.kind == proto::CaseKind::Lhs {
            let local = local_trace(&spec, case, &scratch.0);
            assert!(
                local == bytes,
                "case {} ({:?}) differs from moorsim",
                case.id,
                case.reductions
            );
        }
    }
    // CSV and JSON renderings of the same trace.
    let csv = http()
        .get(format!(
            "{}/v1/cases/{}/trace?format=csv",
            coordinator.url, cases[0].id
        ))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(csv.starts_with("t,surge,sway,heave,roll,pitch,yaw,T1,T2,T3\n"));
    assert_eq!(csv.lines().count(), 402);
    coordinator.stop();
}
