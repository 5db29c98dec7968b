//! Why a plan could not be made. Each message names the cell (and point)
//! at fault and, where it helps, the nearest cell that would work.

use std::fmt;

use crate::base::error::Error;
use crate::services::plan::algorithm::Algorithm;
use crate::services::plan::graph::Connectivity;
use crate::world::grid::Cell;

/// Which end of the requested path an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    /// The start.
    Start,
    /// The goal.
    Goal,
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Endpoint::Start => "start",
            Endpoint::Goal => "goal",
        })
    }
}

/// A planning request that cannot be carried out.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanError {
    /// A map-frame point outside the grid.
    PointOutside {
        /// Start or goal.
        endpoint: Endpoint,
        /// The point, metres.
        point: (f64, f64),
        /// The grid's extent: `(min_x, min_y, max_x, max_y)`, metres.
        extent: (f64, f64, f64, f64),
    },
    /// A cell outside the grid.
    CellOutside {
        /// Start or goal.
        endpoint: Endpoint,
        /// The cell.
        cell: Cell,
        /// Grid width and height in cells.
        size: (usize, usize),
    },
    /// A cell the robot's centre cannot be in.
    Blocked {
        /// Start or goal.
        endpoint: Endpoint,
        /// The cell.
        cell: Cell,
        /// Its centre, metres.
        center: (f64, f64),
        /// `"occupied"`, `"inflated"` (too close to an obstacle) or `"unknown"`.
        reason: &'static str,
        /// The nearest traversable cell and its centre, if the map has one.
        nearest: Option<(Cell, (f64, f64))>,
    },
    /// Start and goal are not connected.
    NoPath {
        /// The start cell.
        start: Cell,
        /// The goal cell.
        goal: Cell,
        /// Cells expanded before the search ran out of frontier.
        expanded: usize,
    },
    /// The algorithm would not be optimal on this connectivity.
    Unsupported {
        /// The algorithm.
        algorithm: Algorithm,
        /// The connectivity.
        connectivity: Connectivity,
    },
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanError::PointOutside {
                endpoint,
                point,
                extent,
            } => write!(
                f,
                "{endpoint} ({:.3}, {:.3}) m is outside the map (x {:.3} … {:.3} m, y {:.3} … {:.3} m)",
                point.0, point.1, extent.0, extent.2, extent.1, extent.3
            ),
            PlanError::CellOutside {
                endpoint,
                cell,
                size,
            } => write!(
                f,
                "{endpoint} cell {cell} is outside the {} × {} cell map",
                size.0, size.1
            ),
            PlanError::Blocked {
                endpoint,
                cell,
                center,
                reason,
                nearest,
            } => {
                write!(
                    f,
                    "{endpoint} cell {cell} at ({:.3}, {:.3}) m is {reason}",
                    center.0, center.1
                )?;
                match nearest {
                    Some((c, p)) => write!(
                        f,
                        "; the nearest free cell is {c} at ({:.3}, {:.3}) m",
                        p.0, p.1
                    ),
                    None => write!(f, "; the map has no free cell"),
                }
            }
            PlanError::NoPath {
                start,
                goal,
                expanded,
            } => write!(
                f,
                "no path from cell {start} to cell {goal}: explored {expanded} cells"
            ),
            PlanError::Unsupported {
                algorithm,
                connectivity,
            } => write!(
                f,
                "{algorithm} is not optimal on a {connectivity}-connected grid; use one of: {}",
                Algorithm::for_connectivity(*connectivity)
                    .iter()
                    .map(|a| a.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }
}

impl std::error::Error for PlanError {}

impl From<PlanError> for Error {
    fn from(e: PlanError) -> Self {
        Error::Request(e.to_string())
    }
}
