//! Planar solids in the map frame: extents, rectangles, polygons, discs.

/// An axis-aligned extent of the world, in metres (map frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Lower-left corner x.
    pub min_x: f64,
    /// Lower-left corner y.
    pub min_y: f64,
    /// Upper-right corner x.
    pub max_x: f64,
    /// Upper-right corner y.
    pub max_y: f64,
}

impl Bounds {
    /// Whether a point lies inside (edges included).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.min_x && x <= self.max_x && y >= self.min_y && y <= self.max_y
    }

    /// Width (x extent) in metres.
    pub fn width(&self) -> f64 {
        self.max_x - self.min_x
    }

    /// Height (y extent) in metres.
    pub fn height(&self) -> f64 {
        self.max_y - self.min_y
    }
}

/// A rectangle: centre, half extents along its own axes, and yaw (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Centre x in metres.
    pub cx: f64,
    /// Centre y in metres.
    pub cy: f64,
    /// Half length along the rectangle's own x axis.
    pub half_x: f64,
    /// Half length along the rectangle's own y axis.
    pub half_y: f64,
    /// Rotation of the rectangle's x axis from the map's, CCW, radians.
    pub yaw: f64,
}

/// A solid shape in the plane (walls, furniture, obstacles).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A rectangle with yaw (walls and boxes).
    Rect(Rect),
    /// A convex polygon, vertices counter-clockwise, metres.
    Polygon(Vec<(f64, f64)>),
    /// A disc: centre and radius in metres.
    Circle {
        /// Centre x.
        cx: f64,
        /// Centre y.
        cy: f64,
        /// Radius.
        radius: f64,
    },
}
