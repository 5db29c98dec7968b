//! The path-planning algorithms by name: which connectivities each is
//! optimal on, and how files and the command line write them.

use std::fmt;
use std::str::FromStr;

use crate::base::error::Error;
use crate::services::plan::graph::Connectivity;
use crate::services::plan::heuristic::Heuristic;

/// A path-planning algorithm. Every one returns an optimal path on the
/// connectivities it supports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Algorithm {
    /// Breadth-first search (`bfs`); 4-connected only, where every move costs the same.
    Bfs,
    /// Dijkstra's algorithm (`dijkstra`).
    Dijkstra,
    /// A* with a heuristic (`astar-euclid`, `astar-manhattan`, `astar-octile`).
    AStar(Heuristic),
}

impl Algorithm {
    /// The thesis's four planners, in its order.
    pub const THESIS: [Algorithm; 4] = [
        Algorithm::Bfs,
        Algorithm::Dijkstra,
        Algorithm::AStar(Heuristic::Euclidean),
        Algorithm::AStar(Heuristic::Manhattan),
    ];

    /// Every planner.
    pub const ALL: [Algorithm; 5] = [
        Algorithm::Bfs,
        Algorithm::Dijkstra,
        Algorithm::AStar(Heuristic::Euclidean),
        Algorithm::AStar(Heuristic::Manhattan),
        Algorithm::AStar(Heuristic::Octile),
    ];

    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Bfs => "bfs",
            Algorithm::Dijkstra => "dijkstra",
            Algorithm::AStar(Heuristic::Euclidean) => "astar-euclid",
            Algorithm::AStar(Heuristic::Manhattan) => "astar-manhattan",
            Algorithm::AStar(Heuristic::Octile) => "astar-octile",
        }
    }

    /// Whether the algorithm is optimal on this connectivity: BFS ignores the
    /// √2 diagonal cost and Manhattan overestimates diagonal moves, so
    /// neither is offered on the 8-connected grid.
    pub fn supports(self, connectivity: Connectivity) -> bool {
        match (self, connectivity) {
            (_, Connectivity::Four) => true,
            (Algorithm::Bfs, Connectivity::Eight) => false,
            (Algorithm::Dijkstra, Connectivity::Eight) => true,
            (Algorithm::AStar(h), Connectivity::Eight) => h.admissible(true),
        }
    }

    /// The planners this connectivity supports (for `--algo all`): the
    /// thesis's four on the 4-connected grid; Dijkstra, A* Euclidean and A*
    /// octile on the 8-connected one.
    pub fn for_connectivity(connectivity: Connectivity) -> &'static [Algorithm] {
        const EIGHT: [Algorithm; 3] = [
            Algorithm::Dijkstra,
            Algorithm::AStar(Heuristic::Euclidean),
            Algorithm::AStar(Heuristic::Octile),
        ];
        match connectivity {
            Connectivity::Four => &Algorithm::THESIS,
            Connectivity::Eight => &EIGHT,
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

impl FromStr for Algorithm {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Error> {
        let s = s.trim();
        Algorithm::ALL
            .into_iter()
            .find(|a| a.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| {
                Error::Request(format!(
                    "unknown algorithm '{s}': expected one of {}",
                    Algorithm::ALL.map(Algorithm::name).join(", ")
                ))
            })
    }
}

impl serde::Serialize for Algorithm {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Algorithm {
    /// By name, as [`FromStr`] reads it (its error names the choices).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        name.parse()
            .map_err(|e: Error| serde::de::Error::custom(e.to_string()))
    }
}
