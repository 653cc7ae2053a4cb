//! What survives a restart: the database's one set of tokens, and the stored traces,
//! which are checked against their rows at every start (lost or damaged files queue
//! their case again, unreferenced files are deleted).

use std::path::PathBuf;
use std::time::Duration;

use proto::api::CaseStatus;

use super::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_database_keeps_the_tokens_it_was_first_opened_with() {
    let scratch = Scratch::new("tokens");
    let db = scratch.0.join("farm.db");
    // Opened first with configured tokens (as `coordinator run` does).
    Coordinator::launch(&db, 0, 30, &Launch::default())
        .unwrap()
        .stop();
    // Then served without any: the same tokens hold, no new ones are made.
    let bare = Launch {
        tokens: None,
        ..Launch::default()
    };
    let c = Coordinator::launch(&db, 0, 30, &bare).unwrap();
    assert!(!c.printed.contains("token (shown once"), "{}", c.printed);
    let r = http()
        .get(format!("{}/v1/campaigns", c.url))
        .bearer_auth(WORKER_TOKEN)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    c.stop();
    // Another token is refused with the reason, unless asked to replace.
    let other = Launch {
        tokens: Some(("another-worker-token", "another-admin-token")),
        ..Launch::default()
    };
    let said = Coordinator::launch(&db, 0, 30, &other)
        .err()
        .expect("refused");
    assert!(said.contains("not this database's"), "{said}");
    let replace = Launch {
        args: vec!["--replace-tokens".into()],
        ..other
    };
    let c = Coordinator::launch(&db, 0, 30, &replace).unwrap();
    for (token, status) in [("another-worker-token", 200), (WORKER_TOKEN, 401)] {
        let r = http()
            .get(format!("{}/v1/campaigns", c.url))
            .bearer_auth(token)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status().as_u16(), status, "{token}");
    }
    c.stop();
}

/// The trace files of campaign `id`, with the case each belongs to.
fn trace_files(data: &Path, id: i64) -> Vec<(i64, PathBuf)> {
    std::fs::read_dir(data.join("traces").join(id.to_string()))
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let case = name.split('-').next().unwrap().parse().unwrap();
            (case, p)
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lost_or_damaged_trace_files_are_found_at_start_and_their_cases_run_again() {
    let scratch = Scratch::new("audit");
    let data = scratch.0.join("moorfarm-data");
    let c = Coordinator::start(&scratch.0, 0, 10);
    let id = create_campaign(&c.url, &small_spec(2, 0, 20.0)).await;
    let mut w = start_worker(&c.url, &scratch.0.join("w"), 2, true);
    wait_for(&c.url, id, Duration::from_secs(180), |i| i.counts.done == 8).await;
    assert!(wait_exit(&mut w, Duration::from_secs(60)).success());
    let port = c.port;
    c.stop();

    // Damage: one file flipped, one emptied (a power loss before a sync), one gone;
    // and two files no row names (a losing attempt cut off by a crash).
    let files = trace_files(&data, id);
    assert_eq!(files.len(), 8);
    let (flipped, emptied, removed) = (&files[0], &files[1], &files[2]);
    let mut bytes = std::fs::read(&flipped.1).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x5a;
    std::fs::write(&flipped.1, bytes).unwrap();
    std::fs::write(&emptied.1, b"").unwrap();
    std::fs::remove_file(&removed.1).unwrap();
    let orphans = [
        data.join("traces")
            .join(id.to_string())
            .join("99999-0123456789abcdef.mftz"),
        data.join("traces/12345/1-0000000000000000.mftz"),
    ];
    std::fs::create_dir_all(orphans[1].parent().unwrap()).unwrap();
    for o in &orphans {
        std::fs::write(o, b"left over").unwrap();
    }

    let c = Coordinator::start(&scratch.0, port, 10);
    let info = campaign(&c.url, id).await;
    assert_eq!(
        (info.counts.done, info.counts.queued),
        (5, 3),
        "{:?}",
        info.counts
    );
    for o in &orphans {
        assert!(!o.exists(), "{} kept", o.display());
    }
    for (case, why) in [
        (flipped.0, "corrupt"),
        (emptied.0, "corrupt"),
        (removed.0, "missing"),
    ] {
        let info = case_info(&c.url, case).await;
        assert_eq!(info.status, CaseStatus::Queued);
        assert!(
            info.failures
                .iter()
                .any(|f| f.contains(why) && f.contains("start-up")),
            "{case}: {:?}",
            info.failures
        );
    }
    // They run again, and every stored trace reads back whole.
    let mut w = start_worker(&c.url, &scratch.0.join("w2"), 2, true);
    wait_for(&c.url, id, Duration::from_secs(180), |i| i.counts.done == 8).await;
    assert!(wait_exit(&mut w, Duration::from_secs(60)).success());
    for case in all_cases(&c.url, id).await {
        let t = proto::Trace::from_bytes(&trace_bytes(&c.url, case.id).await).unwrap();
        assert_eq!(t.len(), 401);
    }
    assert_eq!(trace_files(&data, id).len(), 8);
    c.stop();
}
