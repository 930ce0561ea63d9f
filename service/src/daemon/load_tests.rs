//! Heavy plans share the cores fairly (issue 17, item 10): a light plan on another scene
//! answers within its own deadline while two heavy plans run.

use std::sync::Arc;
use std::time::Duration;

use rummage_schemas::bus::PlanRequest;
use rummage_schemas::keys::SceneId;

use super::Scenes;
use super::tests::engine_panic::{observation, scenes_of};
use crate::store::SceneStore;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn issue_17_a_light_plan_answers_within_its_deadline_while_two_heavy_plans_run() {
    let dir = tempfile::tempdir().unwrap();
    let store = Arc::new(SceneStore::open(dir.path()).unwrap());
    let scenes = Arc::new(scenes_of(store, 4, Duration::from_secs(30)));
    let names = ["heavy-1", "heavy-2", "light"].map(|n| SceneId::new(n).unwrap());
    for id in &names {
        Scenes::outcome(scenes.observe(id, observation(1)).unwrap())
            .await
            .unwrap();
    }
    let target = PlanRequest::for_target([0.04, 0.04, 0.1]);
    let heavy = PlanRequest {
        target_samples: 200_000,
        placement_samples: 61,
        max_horizon: 1,
        deadline_ms: 6_000,
        ..target.clone()
    };
    assert!(super::cores::is_heavy(&heavy));
    let running: Vec<_> = names[..2]
        .iter()
        .map(|id| {
            let (scenes, id, heavy) = (scenes.clone(), id.clone(), heavy.clone());
            tokio::spawn(async move { scenes.plan(&id, heavy).await })
        })
        .collect();
    // Both heavy plans have asked for their cores.
    tokio::time::sleep(Duration::from_millis(300)).await;
    let light = PlanRequest {
        target_samples: 2_000,
        placement_samples: 10,
        max_horizon: 1,
        deadline_ms: 3_000,
        ..target
    };
    let started = std::time::Instant::now();
    let reply = scenes.plan(&names[2], light).await;
    assert!(
        reply.is_ok(),
        "the light plan, after {:?}: {reply:?}",
        started.elapsed()
    );
    for r in running {
        // Each heavy plan is answered, with a plan or its deadline.
        let _ = r.await.unwrap();
    }
}
