//! Planners from outside the crate: a [`CustomPlanner`] is a factory of
//! [`Planner`]s registered under a name, and a [`PlannerChoice`] is what a
//! run is told to plan with, built in or custom. Runs, sweeps and checks
//! take a choice ([`RunOptions::planner`](crate::twin::RunOptions),
//! [`SweepOptions::planners`](crate::batch::sweep::SweepOptions),
//! [`CheckOptions::planner`](crate::batch::check::CheckOptions)), and
//! reports, rows, CSV, statistics and the OMPL log name the planner by its
//! [`PlannerId`], which is spelled as the name alone: a built-in planner's
//! outputs read exactly as they did before custom planners existed.
//!
//! Scene files and the command line name built-in planners only.
//! `docs/custom_planners.md` walks through writing one;
//! [`conformance`](super::conformance) checks one.

use super::{Astar, DstarLite, Goal, Lattice, Mpaa, Planner, SeedRule};
use crate::scene::{self, PlannerKind};
use std::fmt;
use std::sync::Arc;

/// Which planner a run used, as reports, rows and files name it: a built-in
/// [`PlannerKind`] or a custom planner's name. Serialised as the name
/// alone (`"mpaa"`, `"my-wastar"`), so a built-in planner's outputs are
/// those of a `PlannerKind`; read back, a built-in name is the built-in
/// planner and any other valid name (see [`CustomPlanner::new`]) a custom
/// one.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PlannerId {
    /// One of the crate's planners.
    Builtin(PlannerKind),
    /// A planner registered by its caller under this name.
    Custom(Arc<str>),
}

impl PlannerId {
    /// The name: the built-in planner's ([`PlannerKind::name`]) or the
    /// custom planner's.
    pub fn name(&self) -> &str {
        match self {
            PlannerId::Builtin(kind) => kind.name(),
            PlannerId::Custom(name) => name,
        }
    }

    /// The built-in planner, if it is one.
    pub fn builtin(&self) -> Option<PlannerKind> {
        match self {
            PlannerId::Builtin(kind) => Some(*kind),
            PlannerId::Custom(_) => None,
        }
    }

    /// The planner named `name`: built in if it is a built-in name, else
    /// custom if it is a valid custom name.
    pub fn parse(name: &str) -> Result<Self, PlannerNameError> {
        match PlannerKind::ALL.into_iter().find(|k| k.name() == name) {
            Some(kind) => Ok(PlannerId::Builtin(kind)),
            None => {
                valid_custom_name(name)?;
                Ok(PlannerId::Custom(name.into()))
            }
        }
    }
}

impl From<PlannerKind> for PlannerId {
    fn from(kind: PlannerKind) -> Self {
        PlannerId::Builtin(kind)
    }
}

impl PartialEq<PlannerKind> for PlannerId {
    fn eq(&self, other: &PlannerKind) -> bool {
        *self == PlannerId::Builtin(*other)
    }
}

impl fmt::Display for PlannerId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for PlannerId {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for PlannerId {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        PlannerId::parse(&name).map_err(serde::de::Error::custom)
    }
}

/// Why a name cannot be a custom planner's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("planner name {name:?}: {reason}")]
pub struct PlannerNameError {
    /// The name given.
    pub name: String,
    /// What is wrong with it.
    pub reason: &'static str,
}

/// A custom name is one word of ASCII letters, digits, `-`, `_`, `.` and
/// `+` (it names files and is one word in the OMPL log), and not a built-in
/// planner's name (the outputs could not tell the two apart).
fn valid_custom_name(name: &str) -> Result<(), PlannerNameError> {
    let bad = |reason| {
        Err(PlannerNameError {
            name: name.to_string(),
            reason,
        })
    };
    if name.is_empty() {
        return bad("is empty");
    }
    if PlannerKind::ALL.iter().any(|k| k.name() == name) {
        return bad("is a built-in planner's name");
    }
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | '+');
    if !name.chars().all(allowed) {
        return bad("may hold only ASCII letters, digits, '-', '_', '.' and '+'");
    }
    Ok(())
}

/// Makes a planner for one run: given the run's lattice, a goal (the run
/// aims it at each motion's goal with [`Planner::retarget`] before
/// planning) and the scene's `planner.max_expansions` (the limit of one
/// plan, after which it returns [`Outcome::GaveUp`](super::Outcome::GaveUp)).
/// Called once per run, on the thread that runs it: a sweep calls it from
/// its worker threads, so it is `Send + Sync`; the planner it makes need
/// not be.
pub type PlannerFactory = Arc<dyn Fn(&Lattice, Goal, u64) -> Box<dyn Planner> + Send + Sync>;

/// A planner from outside the crate: a factory of planners under a name.
///
/// ```
/// use armtwin::planning::{Astar, CustomPlanner, Planner};
/// let mine = CustomPlanner::new("my-astar", |lattice, goal, max| {
///     Box::new(Astar::new(lattice, goal, max)) as Box<dyn Planner>
/// })
/// .unwrap()
/// .optimal(true);
/// assert_eq!(mine.name(), "my-astar");
/// assert!(CustomPlanner::new("astar", |l, g, m| Box::new(Astar::new(l, g, m)) as Box<dyn Planner>).is_err());
/// ```
#[derive(Clone)]
pub struct CustomPlanner {
    name: Arc<str>,
    factory: PlannerFactory,
    optimal: bool,
    free_space: bool,
}

impl CustomPlanner {
    /// The planner `factory` makes, named `name` in every report, row and
    /// file. The name must be one word of ASCII letters, digits, `-`, `_`,
    /// `.` and `+`, and not a built-in planner's name.
    pub fn new<F>(name: &str, factory: F) -> Result<Self, PlannerNameError>
    where
        F: Fn(&Lattice, Goal, u64) -> Box<dyn Planner> + Send + Sync + 'static,
    {
        valid_custom_name(name)?;
        Ok(Self {
            name: name.into(),
            factory: Arc::new(factory),
            optimal: false,
            free_space: false,
        })
    }

    /// The same planner, claiming (or not) that every path it finds is a
    /// cheapest one in what the oracle knows: the
    /// [`conformance`](super::conformance) check then holds it to that.
    /// Not claimed unless said.
    #[must_use]
    pub fn optimal(mut self, claims: bool) -> Self {
        self.optimal = claims;
        self
    }

    /// The same planner, with goals that carry the free-space cost-to-go
    /// ([`Goal::cost_to_go`]) unless the scene's
    /// `planner.free_space_heuristic` says otherwise; without this, only
    /// where the scene sets it to `true`. Either way
    /// [`Goal::heuristic`] is there.
    #[must_use]
    pub fn with_free_space_heuristic(mut self, by_default: bool) -> Self {
        self.free_space = by_default;
        self
    }

    /// Its name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Whether it claims optimal paths ([`CustomPlanner::optimal`]).
    pub fn claims_optimal(&self) -> bool {
        self.optimal
    }

    /// A planner of this kind, as a run makes one.
    pub fn make(&self, lattice: &Lattice, goal: Goal, max_expansions: u64) -> Box<dyn Planner> {
        (self.factory)(lattice, goal, max_expansions)
    }

    /// Its factory.
    pub fn factory(&self) -> &PlannerFactory {
        &self.factory
    }
}

impl fmt::Debug for CustomPlanner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CustomPlanner")
            .field("name", &self.name)
            .field("optimal", &self.optimal)
            .field("free_space", &self.free_space)
            .finish_non_exhaustive()
    }
}

/// What a run plans with: a built-in planner or a custom one.
#[derive(Debug, Clone)]
pub enum PlannerChoice {
    /// One of the crate's planners (as a scene file names them).
    Builtin(PlannerKind),
    /// A planner from outside the crate.
    Custom(CustomPlanner),
}

impl PlannerChoice {
    /// How outputs name it.
    pub fn id(&self) -> PlannerId {
        match self {
            PlannerChoice::Builtin(kind) => PlannerId::Builtin(*kind),
            PlannerChoice::Custom(c) => PlannerId::Custom(c.name.clone()),
        }
    }

    /// Its name.
    pub fn name(&self) -> &str {
        match self {
            PlannerChoice::Builtin(kind) => kind.name(),
            PlannerChoice::Custom(c) => c.name(),
        }
    }

    /// The built-in planner, if it is one.
    pub fn builtin(&self) -> Option<PlannerKind> {
        match self {
            PlannerChoice::Builtin(kind) => Some(*kind),
            PlannerChoice::Custom(_) => None,
        }
    }

    /// Whether it claims optimal paths: A*, D* Lite and MPAA* do, the seed
    /// rule does not, a custom planner as it was registered.
    pub fn claims_optimal(&self) -> bool {
        match self {
            PlannerChoice::Builtin(kind) => *kind != PlannerKind::UpAndOver,
            PlannerChoice::Custom(c) => c.optimal,
        }
    }

    /// A planner of this choice towards `goal`, giving up after
    /// `max_expansions` expansions in one plan.
    pub fn make(&self, lattice: &Lattice, goal: Goal, max_expansions: u64) -> Box<dyn Planner> {
        match self {
            PlannerChoice::Builtin(kind) => builtin(*kind, lattice, goal, max_expansions),
            PlannerChoice::Custom(c) => c.make(lattice, goal, max_expansions),
        }
    }

    /// Whether a run with the scene's `settings` gives its goals the
    /// free-space cost-to-go ([`scene::PlannerSettings::uses_free_space`] for a
    /// built-in planner; for a custom one, the scene's setting, else as it
    /// was registered).
    pub fn uses_free_space(&self, settings: &scene::PlannerSettings) -> bool {
        match self {
            PlannerChoice::Builtin(kind) => settings.uses_free_space(*kind),
            PlannerChoice::Custom(c) => settings.free_space_heuristic.unwrap_or(c.free_space),
        }
    }
}

impl From<PlannerKind> for PlannerChoice {
    fn from(kind: PlannerKind) -> Self {
        PlannerChoice::Builtin(kind)
    }
}

impl From<CustomPlanner> for PlannerChoice {
    fn from(custom: CustomPlanner) -> Self {
        PlannerChoice::Custom(custom)
    }
}

impl PartialEq<PlannerKind> for PlannerChoice {
    fn eq(&self, other: &PlannerKind) -> bool {
        self.builtin() == Some(*other)
    }
}

impl fmt::Display for PlannerChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A built-in planner of kind `kind` towards `goal`, giving up after
/// `max_expansions` expansions in one plan.
pub(super) fn builtin(
    kind: PlannerKind,
    lattice: &Lattice,
    goal: Goal,
    max_expansions: u64,
) -> Box<dyn Planner> {
    match kind {
        PlannerKind::Astar => Box::new(Astar::new(lattice, goal, max_expansions)),
        PlannerKind::DstarLite => Box::new(DstarLite::new(lattice, goal, max_expansions)),
        PlannerKind::UpAndOver => Box::new(SeedRule::new(lattice, goal, max_expansions)),
        PlannerKind::Mpaa => Box::new(Mpaa::new(lattice, goal, max_expansions)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_spelled_as_their_names() {
        for kind in PlannerKind::ALL {
            let id = PlannerId::from(kind);
            let json = serde_json::to_string(&id).unwrap();
            assert_eq!(json, serde_json::to_string(&kind).unwrap());
            assert_eq!(serde_json::from_str::<PlannerId>(&json).unwrap(), id);
        }
        let custom: PlannerId = serde_json::from_str("\"my-wastar\"").unwrap();
        assert_eq!(custom, PlannerId::Custom("my-wastar".into()));
        assert_eq!(serde_json::to_string(&custom).unwrap(), "\"my-wastar\"");
        assert!(serde_json::from_str::<PlannerId>("\"two words\"").is_err());
        assert!(serde_json::from_str::<PlannerId>("\"\"").is_err());
    }

    #[test]
    fn custom_names_are_words_and_not_built_in() {
        let make = |l: &Lattice, g, m| Box::new(Astar::new(l, g, m)) as Box<dyn Planner>;
        for bad in ["", "mpaa", "dstar-lite", "astar", "seed", "a b", "a,b", "ä"] {
            assert!(CustomPlanner::new(bad, make).is_err(), "{bad:?}");
        }
        for good in ["wastar-1.5", "gbfs", "My_Planner+2"] {
            assert_eq!(CustomPlanner::new(good, make).unwrap().name(), good);
        }
    }
}
