//! Every Zenoh key expression Rummage uses, built in one place, with what travels on it.
//!
//! A scene is one robot's shelf, named by a scene id of 1 to 64 characters from
//! `[A-Za-z0-9_.-]` (so that it is always exactly one key chunk).
//!
//! | key | kind | request → reply |
//! |---|---|---|
//! | `rummage/<scene>/observation` | put | [`crate::bus::ObservationPut`] (errors on `events`) |
//! | `rummage/<scene>/plan` | query | [`crate::bus::PlanRequest`] → [`crate::bus::PlanReply`] |
//! | `rummage/<scene>/world` | query | [`crate::bus::WorldRequest`] → [`crate::bus::WorldReply`] |
//! | `rummage/<scene>/executed` | put | [`crate::bus::ExecutedPut`] (errors on `events`) |
//! | `rummage/<scene>/reset` | query | [`crate::bus::ResetRequest`] → [`crate::bus::ResetReply`] |
//! | `rummage/<scene>/events` | published by the daemon | [`crate::bus::Event`] |
//! | `rummage/@daemons/<id>` | liveliness token | none: present while the daemon runs |
//! | `rummage/@daemons/<id>/session/<zid>` | liveliness token | none: the Zenoh session the daemon replies from |
//! | `rummage/@daemons/<id>/status` | query | empty → [`crate::bus::DaemonStatus`] |
//!
//! A failed query is answered with `reply_err` carrying a [`crate::bus::ErrorReply`]. Every
//! payload is bincode or JSON, told apart by the Zenoh encoding ([`crate::Encoding::mime`]);
//! replies come in the encoding of the request.

/// The first chunk of every key.
pub const ROOT: &str = "rummage";
/// Where daemons announce themselves.
pub const DAEMONS: &str = "rummage/@daemons";
/// Longest scene (and daemon) id.
pub const MAX_ID_LEN: usize = 64;

/// The parts of a scene's key space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SceneKey {
    /// `observation` (put).
    Observation,
    /// `plan` (query).
    Plan,
    /// `world` (query).
    World,
    /// `executed` (put).
    Executed,
    /// `reset` (query).
    Reset,
    /// `events` (published).
    Events,
}

impl SceneKey {
    /// Every part, in the table's order.
    pub const ALL: [SceneKey; 6] = [
        Self::Observation,
        Self::Plan,
        Self::World,
        Self::Executed,
        Self::Reset,
        Self::Events,
    ];

    /// The last chunk of the key.
    pub fn chunk(self) -> &'static str {
        match self {
            Self::Observation => "observation",
            Self::Plan => "plan",
            Self::World => "world",
            Self::Executed => "executed",
            Self::Reset => "reset",
            Self::Events => "events",
        }
    }

    /// The key of this part for one scene.
    pub fn of(self, scene: &SceneId) -> String {
        format!("{ROOT}/{}/{}", scene.as_str(), self.chunk())
    }

    /// The key expression matching this part of every scene (`rummage/*/<chunk>`).
    pub fn every_scene(self) -> String {
        format!("{ROOT}/*/{}", self.chunk())
    }

    /// The key expression matching this part of the scenes `owned` names.
    pub fn of_scenes(self, owned: &ScenePattern) -> String {
        format!("{ROOT}/{}/{}", owned.chunk, self.chunk())
    }
}

/// The scenes one daemon owns, as a glob over scene ids: `*` (every scene), `kitchen-*`,
/// `*-fridge`, `lab-3` (one scene). It becomes one key-expression chunk (`kitchen-$*`), so
/// a daemon declares its queryables and subscribers only for the scenes it owns, and Zenoh
/// routes each scene's queries to its owner.
///
/// ```
/// use rummage_schemas::keys::{ScenePattern, SceneKey};
/// let owned = ScenePattern::new("kitchen-*").unwrap();
/// assert_eq!(SceneKey::Plan.of_scenes(&owned), "rummage/kitchen-$*/plan");
/// assert!(owned.matches("kitchen-fridge") && !owned.matches("pantry"));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ScenePattern {
    glob: String,
    chunk: String,
}

impl ScenePattern {
    /// Checks `glob`: id characters and `*`, no `**`.
    pub fn new(glob: &str) -> Result<Self, IdError> {
        if glob.is_empty() || glob.len() > MAX_ID_LEN {
            return Err(IdError::Length(glob.chars().count()));
        }
        if let Some(c) = glob
            .chars()
            .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-' | '*')))
        {
            return Err(IdError::Character(c));
        }
        if glob.contains("**") {
            return Err(IdError::Character('*'));
        }
        let chunk = if glob == "*" {
            "*".to_string()
        } else {
            glob.replace('*', "$*")
        };
        Ok(Self {
            glob: glob.to_string(),
            chunk,
        })
    }

    /// The glob as given.
    pub fn as_str(&self) -> &str {
        &self.glob
    }

    /// Whether scene `id` is one of these.
    pub fn matches(&self, id: &str) -> bool {
        let parts: Vec<&str> = self.glob.split('*').collect();
        let (first, last) = (parts[0], parts[parts.len() - 1]);
        if parts.len() == 1 {
            return id == first;
        }
        if !id.starts_with(first) || !id[first.len()..].ends_with(last) || id.len() < first.len() + last.len()
        {
            return false;
        }
        let mut rest = &id[first.len()..id.len() - last.len()];
        for middle in &parts[1..parts.len() - 1] {
            match rest.find(middle) {
                Some(i) => rest = &rest[i + middle.len()..],
                None => return false,
            }
        }
        true
    }
}

/// A scene id (or daemon id) that is known to be one valid key chunk.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SceneId(String);

/// Why a string is not a valid id.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum IdError {
    /// Empty, or longer than [`MAX_ID_LEN`].
    #[error("an id has 1 to {MAX_ID_LEN} characters, this one {0}")]
    Length(usize),
    /// A character outside `[A-Za-z0-9_.-]`, or an id starting with `@`.
    #[error("{0:?} is not allowed in an id (use A-Z, a-z, 0-9, '_', '.', '-')")]
    Character(char),
}

impl SceneId {
    /// Checks `id`.
    pub fn new(id: impl Into<String>) -> Result<Self, IdError> {
        let id = id.into();
        if id.is_empty() || id.len() > MAX_ID_LEN {
            return Err(IdError::Length(id.chars().count()));
        }
        if let Some(c) = id
            .chars()
            .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-')))
        {
            return Err(IdError::Character(c));
        }
        Ok(Self(id))
    }

    /// The id.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl std::fmt::Display for SceneId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Reads `rummage/<scene>/<chunk>` back into its scene and part.
pub fn parse(key: &str) -> Option<(SceneId, SceneKey)> {
    let mut parts = key.split('/');
    let (root, scene, chunk) = (parts.next()?, parts.next()?, parts.next()?);
    if root != ROOT || parts.next().is_some() {
        return None;
    }
    let part = SceneKey::ALL.into_iter().find(|k| k.chunk() == chunk)?;
    Some((SceneId::new(scene).ok()?, part))
}

/// The one key expression a daemon answers queries on for the scenes `owned` names
/// (`rummage/<owned>/**`): every part, so that a query on a part that is not a query (or
/// does not exist) is answered with the `key` error instead of nothing.
pub fn scene_queries(owned: &ScenePattern) -> String {
    format!("{ROOT}/{}/**", owned.chunk)
}

/// The liveliness token of daemon `id`.
pub fn daemon_token(id: &SceneId) -> String {
    format!("{DAEMONS}/{}", id.as_str())
}

/// The second liveliness token of daemon `id`, naming the Zenoh session `zid` it answers
/// from: clients take a reply only from a session named by such a token (where the access
/// control lets only daemons hold `rummage/@daemons/**` tokens, a robot cannot pose as a
/// daemon).
pub fn daemon_session_token(id: &SceneId, zid: &str) -> String {
    format!("{DAEMONS}/{}/session/{zid}", id.as_str())
}

/// Matches every daemon's session token.
pub fn every_daemon_session() -> String {
    format!("{DAEMONS}/*/session/*")
}

/// The daemon id and Zenoh session id of a session token's key.
pub fn session_of_token(key: &str) -> Option<(&str, &str)> {
    let rest = key.strip_prefix(DAEMONS)?.strip_prefix('/')?;
    let (id, zid) = rest.split_once("/session/")?;
    (!id.is_empty() && !id.contains('/') && !zid.is_empty() && !zid.contains('/')).then_some((id, zid))
}

/// The status queryable of daemon `id`.
pub fn daemon_status(id: &SceneId) -> String {
    format!("{DAEMONS}/{}/status", id.as_str())
}

/// Matches every daemon's liveliness token.
pub fn every_daemon() -> String {
    format!("{DAEMONS}/*")
}

/// Matches every daemon's status queryable.
pub fn every_daemon_status() -> String {
    format!("{DAEMONS}/*/status")
}

/// The daemon id of a liveliness token's key.
pub fn daemon_of_token(key: &str) -> Option<&str> {
    key.strip_prefix(DAEMONS)?
        .strip_prefix('/')
        .filter(|id| !id.contains('/'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_round_trip() {
        let scene = SceneId::new("fridge-1").unwrap();
        for part in SceneKey::ALL {
            let key = part.of(&scene);
            assert_eq!(parse(&key), Some((scene.clone(), part)));
        }
        assert_eq!(SceneKey::Plan.of(&scene), "rummage/fridge-1/plan");
        assert_eq!(SceneKey::Plan.every_scene(), "rummage/*/plan");
        assert_eq!(daemon_status(&scene), "rummage/@daemons/fridge-1/status");
        assert_eq!(daemon_of_token("rummage/@daemons/d1"), Some("d1"));
        assert_eq!(daemon_of_token("rummage/@daemons/d1/status"), None);
        let session = daemon_session_token(&scene, "a1b2");
        assert_eq!(session, "rummage/@daemons/fridge-1/session/a1b2");
        assert_eq!(session_of_token(&session), Some(("fridge-1", "a1b2")));
        assert_eq!(daemon_of_token(&session), None);
        assert_eq!(session_of_token("rummage/@daemons/d1"), None);
        assert_eq!(session_of_token("rummage/@daemons/d1/session/"), None);
        assert_eq!(session_of_token("rummage/@daemons/d1/session/a/b"), None);
    }

    #[test]
    fn bad_ids_are_refused() {
        assert_eq!(SceneId::new(""), Err(IdError::Length(0)));
        assert_eq!(SceneId::new("a/b"), Err(IdError::Character('/')));
        assert_eq!(SceneId::new("a*"), Err(IdError::Character('*')));
        assert_eq!(SceneId::new("@x"), Err(IdError::Character('@')));
        assert!(SceneId::new("x".repeat(65)).is_err());
        assert_eq!(parse("rummage/a/b/plan"), None);
        assert_eq!(parse("rummage/a/unknown"), None);
    }
}

#[cfg(test)]
mod pattern_tests {
    use super::*;

    #[test]
    fn issue_8_scene_globs_match_as_zenoh_routes_them() {
        let p = |g: &str| ScenePattern::new(g).unwrap();
        assert_eq!(SceneKey::World.of_scenes(&p("*")), "rummage/*/world");
        assert_eq!(SceneKey::World.of_scenes(&p("lab-3")), "rummage/lab-3/world");
        assert_eq!(
            SceneKey::World.of_scenes(&p("*-fridge")),
            "rummage/$*-fridge/world"
        );
        assert!(p("*").matches("anything"));
        assert!(p("lab-3").matches("lab-3") && !p("lab-3").matches("lab-30"));
        assert!(p("*-fridge").matches("kitchen-fridge") && !p("*-fridge").matches("fridge"));
        assert!(p("a*b*c").matches("abc") && p("a*b*c").matches("axxbyyc") && !p("a*b*c").matches("acb"));
        assert!(ScenePattern::new("kitchen/*").is_err());
        assert!(ScenePattern::new("**").is_err());
        assert!(ScenePattern::new("").is_err());
    }
}
