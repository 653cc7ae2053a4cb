//! Chaos: a small campaign while workers and the coordinator are SIGKILLed at
//! seeded random moments, then left to finish. Whatever was cut off — a lease, a
//! simulation, an upload mid-body or between its file and its commit — the end state
//! must be the one an undisturbed run reaches: every case done exactly once, every
//! stored trace whole (its CRC checked on reading), one file per case and no other.

use std::time::Duration;

use proto::api::CaseStatus;

use super::*;

/// SplitMix64: a seeded, dependency-free sequence for the kill schedule.
struct Schedule(u64);

impl Schedule {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A delay in [lo, hi) ms.
    fn millis(&mut self, lo: u64, hi: u64) -> Duration {
        Duration::from_millis(lo + self.next() % (hi - lo))
    }
}

/// Kill cycles before the campaign is left to finish.
const CYCLES: usize = 8;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkills_at_random_moments_lose_and_duplicate_nothing() {
    let scratch = Scratch::new("chaos");
    let db = scratch.0.join("farm.db");
    let data = scratch.0.join("moorfarm-data");
    let mut schedule = Schedule(0x6d6f_6f72_6661_726d);
    // 2 s leases: a killed worker's case is back in the queue quickly.
    let mut coordinator = Coordinator::start_db(&db, 0, 2);
    let port = coordinator.port;
    let spec = small_spec(3, 0, 20.0);
    let id = create_campaign(&coordinator.url, &spec).await;
    let total = 27;
    let mut workers: Vec<Child> = (0..2)
        .map(|k| start_worker(&coordinator.url, &scratch.0.join(format!("w{k}")), 1, false))
        .collect();
    let mut kills = (0, 0);
    for cycle in 0..CYCLES {
        tokio::time::sleep(schedule.millis(200, 1500)).await;
        match schedule.next() % 3 {
            0 => {
                coordinator.child.kill().unwrap();
                let _ = coordinator.child.wait();
                kills.0 += 1;
                tokio::time::sleep(schedule.millis(0, 500)).await;
                coordinator = Coordinator::start_db(&db, port, 2);
            }
            1 => {
                let k = usize::try_from(schedule.next() % 2).unwrap();
                workers[k].kill().unwrap();
                let _ = workers[k].wait();
                kills.1 += 1;
                workers[k] = start_worker(
                    &coordinator.url,
                    &scratch.0.join(format!("w{k}-{cycle}")),
                    1,
                    false,
                );
            }
            _ => {
                coordinator.child.kill().unwrap();
                let _ = coordinator.child.wait();
                for w in &mut workers {
                    w.kill().unwrap();
                    let _ = w.wait();
                }
                kills.0 += 1;
                kills.1 += 2;
                coordinator = Coordinator::start_db(&db, port, 2);
                for (k, w) in workers.iter_mut().enumerate() {
                    *w = start_worker(
                        &coordinator.url,
                        &scratch.0.join(format!("w{k}-{cycle}")),
                        1,
                        false,
                    );
                }
            }
        }
    }
    assert!(kills.0 > 0 && kills.1 > 0, "the schedule killed {kills:?}");
    // Left to finish: the workers that run now exit when the queue is empty.
    for w in &mut workers {
        w.kill().unwrap();
        let _ = w.wait();
    }
    let mut finishers: Vec<Child> = (0..2)
        .map(|k| start_worker(&coordinator.url, &scratch.0.join(format!("f{k}")), 1, true))
        .collect();
    let info = wait_for(&coordinator.url, id, Duration::from_secs(300), |c| {
        c.counts.done + c.counts.failed == total
    })
    .await;
    assert_eq!(info.counts.done, total, "{:?}", info.counts);
    for f in &mut finishers {
        assert!(wait_exit(f, Duration::from_secs(60)).success());
    }
    // A clean restart finds nothing to repair: the state was whole before it.
    coordinator.stop();
    let coordinator = Coordinator::start_db(&db, port, 2);
    let cases = all_cases(&coordinator.url, id).await;
    assert_eq!(cases.len(), usize::try_from(total).unwrap());
    let mut seen = std::collections::HashSet::new();
    for c in &cases {
        assert_eq!(c.status, CaseStatus::Done, "{c:?}");
        assert!(seen.insert((c.kind, c.index)), "duplicate case {c:?}");
        assert!(!c.failures.iter().any(|f| f.contains("start-up")), "{c:?}");
        let t = proto::Trace::from_bytes(&trace_bytes(&coordinator.url, c.id).await).unwrap();
        assert_eq!(t.len(), 401);
    }
    let files = std::fs::read_dir(data.join("traces").join(id.to_string()))
        .unwrap()
        .count();
    assert_eq!(files, cases.len(), "one file per case");
    coordinator.stop();
}
