//! The view's topics and frame ids, built in one place: `/rummage/<scene>/<topic>` for what
//! the daemon believes, `/sim/<topic>` for the simulator's truth.

/// A topic of one scene, under `/rummage/<scene>/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SceneTopic {
    /// The latest observation (`PointCloud`, camera frame).
    Cloud,
    /// The world model's occupied and unknown voxels (`VoxelGrid`, support frame).
    World,
    /// The objects and the support plane (`SceneUpdate`).
    Objects,
    /// The target samples still hidden, and those the latest plan reveals (`PointCloud`).
    Samples,
    /// The latest plan's moves (`SceneUpdate`).
    Plan,
    /// One line per request and per event (`Log`).
    Status,
    /// World → support → camera (`FrameTransforms`).
    Transforms,
}

impl SceneTopic {
    /// Every topic of a scene.
    #[cfg(test)]
    pub const ALL: [SceneTopic; 7] = [
        SceneTopic::Cloud,
        SceneTopic::World,
        SceneTopic::Objects,
        SceneTopic::Samples,
        SceneTopic::Plan,
        SceneTopic::Status,
        SceneTopic::Transforms,
    ];

    /// The last part of the topic.
    pub fn name(self) -> &'static str {
        match self {
            SceneTopic::Cloud => "cloud",
            SceneTopic::World => "world",
            SceneTopic::Objects => "objects",
            SceneTopic::Samples => "samples",
            SceneTopic::Plan => "plan",
            SceneTopic::Status => "status",
            SceneTopic::Transforms => "transforms",
        }
    }

    /// `/rummage/<scene>/<name>`.
    pub fn of(self, scene: &str) -> String {
        format!("/rummage/{scene}/{}", self.name())
    }
}

/// A topic of the simulator's truth, under `/sim/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SimTopic {
    /// Every true object, the hidden ones in their own colour (`SceneUpdate`).
    Objects,
    /// The target (`SceneUpdate`).
    Target,
}

impl SimTopic {
    /// `/sim/<name>`.
    pub fn topic(self) -> &'static str {
        match self {
            SimTopic::Objects => "/sim/objects",
            SimTopic::Target => "/sim/target",
        }
    }
}

/// The frames of a scene: its observations' world frame, its support (model) frame, the
/// latest camera.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SceneFrame {
    /// The frame of the observations' `world_from_camera`.
    World,
    /// The support frame: every pose of the objects, the model and the plan.
    Support,
    /// The latest camera.
    Camera,
}

/// The frame id of `frame` in scene `scene`: `<scene>/world`, `<scene>/support`,
/// `<scene>/camera`.
pub fn frame_id(scene: &str, frame: SceneFrame) -> String {
    let name = match frame {
        SceneFrame::World => "world",
        SceneFrame::Support => "support",
        SceneFrame::Camera => "camera",
    };
    format!("{scene}/{name}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_18_topics_are_under_the_scene() {
        assert_eq!(SceneTopic::Cloud.of("kitchen-1"), "/rummage/kitchen-1/cloud");
        assert_eq!(SceneTopic::Transforms.of("s"), "/rummage/s/transforms");
        assert_eq!(frame_id("s", SceneFrame::Support), "s/support");
        let names: std::collections::BTreeSet<_> = SceneTopic::ALL.iter().map(|t| t.name()).collect();
        assert_eq!(names.len(), SceneTopic::ALL.len());
    }
}
