//! The reservation table of prioritised planning: the routes of the
//! robots planned before, which a later robot's search must keep clear of
//! (Erdmann & Lozano-Pérez 1987, "On multiple moving objects",
//! Algorithmica 2).

use crate::services::fleet::route::{TimedRoute, distance};

/// The routes reserved so far.
#[derive(Debug, Clone, Default)]
pub struct Reservations {
    routes: Vec<TimedRoute>,
}

impl Reservations {
    /// Reserves `route`.
    pub fn add(&mut self, route: TimedRoute) {
        self.routes.push(route);
    }

    /// The routes reserved, in the order they were.
    pub fn routes(&self) -> &[TimedRoute] {
        &self.routes
    }

    /// Whether some reserved robot is closer than `separation` to `p` at `tick`.
    pub fn conflicts(&self, p: (f64, f64), tick: u32, separation: f64) -> bool {
        self.routes
            .iter()
            .any(|r| distance(r.position_at(tick), p) < separation)
    }

    /// The last tick a reserved robot is within `separation` of `p`
    /// (`u32::MAX`: one ends there); `None` when none comes near.
    pub fn last_within(&self, p: (f64, f64), separation: f64) -> Option<u32> {
        self.routes
            .iter()
            .filter_map(|r| r.last_within(p, separation))
            .max()
    }

    /// The tick the last reserved robot reaches its end.
    pub fn end_tick(&self) -> u32 {
        self.routes
            .iter()
            .map(TimedRoute::end_tick)
            .max()
            .unwrap_or(0)
    }
}
