//! Drawing helpers every figure shares: an in-memory bitmap written whole as
//! PNG, the bundled font, map-frame panels, and the occupancy grid.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

use crate::base::error::{Error, Result};
use crate::world::grid::{Cell, INFLATED, OCCUPIED_THRESHOLD, OccupancyGrid, UNKNOWN};

/// The font every label uses, shipped with the crate so figures need no
/// system fonts (DejaVu Sans, see assets/fonts/DejaVuSans.LICENSE).
static FONT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/fonts/DejaVuSans.ttf"
));
static REGISTER: Once = Once::new();

/// The bitmap backend figures draw on.
pub type Canvas<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// A plotters failure as a crate error.
pub fn draw_error(e: impl std::fmt::Display) -> Error {
    Error::Request(format!("drawing the figure failed: {e}"))
}

/// Renders `width × height` pixels with `draw` and writes them to `path` as a
/// PNG, whole or not at all.
pub fn render_png(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&Canvas) -> Result<()>,
) -> Result<()> {
    REGISTER.call_once(|| {
        // The font is compiled in and known good; a failure leaves the default.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
    let mut pixels = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        draw(&root)?;
        root.present().map_err(draw_error)?;
    }
    let image = image::RgbImage::from_raw(width, height, pixels)
        .ok_or_else(|| Error::Request("figure buffer has the wrong size".into()))?;
    let mut png = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut png, image::ImageFormat::Png)
        .map_err(|e| Error::Request(format!("encoding PNG: {e}")))?;
    crate::base::error::write_atomic(path, png.get_ref())
}

/// Colours of grid cells.
pub fn cell_colour(value: i8) -> Option<RGBColor> {
    match value {
        UNKNOWN => Some(RGBColor(200, 200, 200)),
        INFLATED => Some(RGBColor(225, 225, 225)),
        v if v >= OCCUPIED_THRESHOLD => Some(RGBColor(40, 40, 40)),
        _ => None,
    }
}

/// The map extent of a grid: `(min_x..max_x, min_y..max_y)`, metres.
pub fn grid_extent(grid: &OccupancyGrid) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let (ox, oy) = grid.origin();
    let r = grid.resolution();
    (
        ox..ox + grid.width() as f64 * r,
        oy..oy + grid.height() as f64 * r,
    )
}

/// A chart over the grid's extent, with axes in metres and a caption.
pub fn map_chart<'a, 'b>(
    area: &'a Canvas<'b>,
    grid: &OccupancyGrid,
    caption: &str,
) -> Result<XyChart<'a, 'b>> {
    let (xs, ys) = grid_extent(grid);
    extent_chart(area, xs, ys, caption)
}

/// A map-frame chart over `xs × ys` metres, with axes in metres and a caption.
pub fn extent_chart<'a, 'b>(
    area: &'a Canvas<'b>,
    xs: std::ops::Range<f64>,
    ys: std::ops::Range<f64>,
    caption: &str,
) -> Result<XyChart<'a, 'b>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(36)
        .build_cartesian_2d(xs, ys)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 11))
        .draw()
        .map_err(draw_error)?;
    Ok(chart)
}

/// Fills the given cells of `grid` with `colour` on a map chart.
pub fn fill_cells<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    grid: &OccupancyGrid,
    cells: impl Iterator<Item = (Cell, RGBColor)>,
) -> Result<()> {
    let (ox, oy) = grid.origin();
    let r = grid.resolution();
    chart
        .draw_series(cells.map(|(c, colour)| {
            let x0 = ox + c.x as f64 * r;
            let y0 = oy + c.y as f64 * r;
            Rectangle::new([(x0, y0), (x0 + r, y0 + r)], colour.filled())
        }))
        .map_err(|e| draw_error(e.to_string()))?;
    Ok(())
}

/// Draws the grid's non-free cells.
pub fn draw_grid<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    grid: &OccupancyGrid,
) -> Result<()> {
    let cells = (0..grid.len()).filter_map(|i| {
        let c = grid.cell_at(i)?;
        cell_colour(grid.get(c)?).map(|colour| (c, colour))
    });
    fill_cells(chart, grid, cells)
}

/// A chart over two f64 axes, as every figure here draws.
pub type XyChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Draws `points` as a line of `colour`, named `name` in the legend.
pub fn labelled_line(
    chart: &mut XyChart,
    points: Vec<(f64, f64)>,
    colour: RGBColor,
    name: &str,
) -> Result<()> {
    chart
        .draw_series(LineSeries::new(points, colour.stroke_width(2)))
        .map_err(|e| draw_error(e.to_string()))?
        .label(name)
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 14, y)], colour));
    Ok(())
}

/// Draws the chart's legend.
pub fn draw_legend<'a, 'b: 'a>(chart: &mut XyChart<'a, 'b>) -> Result<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()
        .map_err(draw_error)
}

/// The panel of position errors against the truth over time, `t0..t1` s:
/// each series `(name, [(t, error m)])` a line (colours 3, 4, … of the
/// palette), an empty one left out.
pub fn error_panel(
    area: &Canvas,
    (t0, t1): (f64, f64),
    series: Vec<(&str, Vec<(f64, f64)>)>,
) -> Result<()> {
    let e_max = series
        .iter()
        .flat_map(|(_, points)| points.iter().map(|p| p.1))
        .fold(0.01, f64::max)
        * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption("position error against the truth", ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(32)
        .y_label_area_size(56)
        .build_cartesian_2d(t0..t1, 0.0..e_max)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("error (m)")
        .label_style(("sans-serif", 11))
        .draw()
        .map_err(draw_error)?;
    for (i, (name, points)) in series.into_iter().enumerate() {
        if !points.is_empty() {
            labelled_line(&mut chart, points, palette(i + 3), name)?;
        }
    }
    draw_legend(&mut chart)
}

/// Distinct colours for series, in order.
pub fn palette(i: usize) -> RGBColor {
    const COLOURS: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    COLOURS[i % COLOURS.len()]
}
