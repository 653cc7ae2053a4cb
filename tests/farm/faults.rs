//! Faults: a worker killed mid-case, a coordinator restarted mid-campaign.

use std::time::Duration;

use proto::api::CaseStatus;

use super::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_killed_workers_case_is_leased_again_and_completes_once() {
    let scratch = Scratch::new("kill");
    // 2 s leases: the killed worker's case returns to the queue quickly.
    let coordinator = Coordinator::start(&scratch.0, 0, 2);
    // 480 s records: a case takes long enough (≈ 1 s) that the victim is killed
    // mid-simulation even on a loaded machine (the campaign is polled every 200 ms).
    let spec = small_spec(2, 0, 480.0);
    let id = create_campaign(&coordinator.url, &spec).await;
    let mut victim = start_worker(&coordinator.url, &scratch.0.join("victim"), 1, false);
    // Wait until the victim holds a case, then SIGKILL it mid-simulation.
    wait_for(&coordinator.url, id, Duration::from_secs(120), |c| {
        c.counts.leased == 1
    })
    .await;
    let held = all_cases(&coordinator.url, id)
        .await
        .into_iter()
        .find(|c| c.status == CaseStatus::Leased)
        .unwrap();
    victim.kill().unwrap();
    let _ = victim.wait();
    let mut rescuer = start_worker(&coordinator.url, &scratch.0.join("rescuer"), 2, true);
    let info = wait_for(&coordinator.url, id, Duration::from_secs(300), |c| {
        c.counts.done + c.counts.failed == 8
    })
    .await;
    assert_eq!(info.counts.done, 8, "{:?}", info.counts);
    assert!(wait_exit(&mut rescuer, Duration::from_secs(60)).success());
    let cases = all_cases(&coordinator.url, id).await;
    let again = cases.iter().find(|c| c.id == held.id).unwrap();
    assert_eq!(again.attempts, 2, "{again:?}");
    assert!(
        again.failures.iter().any(|f| f.contains("lease expired")),
        "{:?}",
        again.failures
    );
    // Exactly one trace per case on disk, packed as the workers upload them.
    let files: Vec<std::path::PathBuf> =
        std::fs::read_dir(scratch.0.join("moorfarm-data/traces").join(id.to_string()))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
    let packed = files
        .iter()
        .filter(|p| {
            p.extension()
                .is_some_and(|x| x == proto::packed::PACKED_EXTENSION)
        })
        .count();
    assert_eq!(packed, 8, "{files:?}");
    assert_eq!(files.len(), 8, "{files:?}");
    for c in &cases {
        let t = proto::Trace::from_bytes(&trace_bytes(&coordinator.url, c.id).await).unwrap();
        assert_eq!(t.len(), 9601);
    }
    coordinator.stop();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_coordinator_restart_mid_campaign_loses_and_duplicates_nothing() {
    let scratch = Scratch::new("restart");
    let first = Coordinator::start(&scratch.0, 0, 10);
    let port = first.port;
    let spec = small_spec(3, 0, 20.0);
    let id = create_campaign(&first.url, &spec).await;
    let mut worker = start_worker(&first.url, &scratch.0.join("w"), 2, true);
    wait_for(&first.url, id, Duration::from_secs(120), |c| {
        c.counts.done >= 4
    })
    .await;
    first.stop();
    // The worker keeps retrying (backoff) while the coordinator is down.
    tokio::time::sleep(Duration::from_secs(2)).await;
    let second = Coordinator::start(&scratch.0, port, 10);
    let info = wait_for(&second.url, id, Duration::from_secs(300), |c| {
        c.counts.done + c.counts.failed == 27
    })
    .await;
    assert_eq!(info.counts.done, 27, "{:?}", info.counts);
    assert!(wait_exit(&mut worker, Duration::from_secs(90)).success());
    let cases = all_cases(&second.url, id).await;
    assert_eq!(cases.len(), 27);
    let mut seen = std::collections::HashSet::new();
    for c in &cases {
        assert!(seen.insert((c.kind, c.index)), "duplicate case {c:?}");
        let t = proto::Trace::from_bytes(&trace_bytes(&second.url, c.id).await).unwrap();
        assert_eq!(t.len(), 401);
    }
    second.stop();
}
