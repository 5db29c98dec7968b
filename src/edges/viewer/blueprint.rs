//! The layout a recording opens with: the map on the left; wheel and command
//! series, localization error, field components and the event log stacked
//! on the right.

use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintOpts, ContainerLike, Horizontal, Spatial2DView,
    TextLogView, TimeSeriesView, Vertical,
};

use crate::edges::viewer::entities as path;

/// The blueprint, made the active and default layout.
pub fn layout() -> BlueprintOpts {
    let map = Spatial2DView::new("map").with_contents(path::MAP_ROOTS.map(|r| format!("/{r}/**")));
    let series = |name: &str, roots: &[&str]| -> ContainerLike {
        TimeSeriesView::new(name)
            .with_contents(roots.iter().map(|r| format!("/{r}/**")))
            .into()
    };
    let side = Vertical::new([
        series(
            "wheels and commands",
            &[path::SERIES_WHEELS, path::SERIES_COMMAND],
        ),
        series("localization error", &[path::SERIES_ERROR]),
        series("magnetometer (µT)", &[path::SERIES_FIELD]),
        TextLogView::new("events")
            .with_contents([format!("/{}/**", path::EVENTS)])
            .into(),
    ]);
    let root = Horizontal::new([map.into(), side.into()]).with_column_shares([2.0, 1.0]);
    BlueprintOpts {
        blueprint: Blueprint::new(root),
        activation: BlueprintActivation::default(),
    }
}
