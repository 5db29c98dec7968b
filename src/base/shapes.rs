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

impl Bounds {
    /// The smallest bounds holding all the points; `None` when there are none.
    pub fn around(points: impl IntoIterator<Item = (f64, f64)>) -> Option<Bounds> {
        let mut it = points.into_iter();
        let (x0, y0) = it.next()?;
        let mut b = Bounds {
            min_x: x0,
            min_y: y0,
            max_x: x0,
            max_y: y0,
        };
        for (x, y) in it {
            b.min_x = b.min_x.min(x);
            b.min_y = b.min_y.min(y);
            b.max_x = b.max_x.max(x);
            b.max_y = b.max_y.max(y);
        }
        Some(b)
    }
}

impl Rect {
    /// A wall: the rectangle around the centre line `from`–`to`, `thickness`
    /// wide, with square caps of half the thickness at both ends so that walls
    /// meeting at a corner close it. `None` for a zero-length line.
    pub fn from_segment(from: (f64, f64), to: (f64, f64), thickness: f64) -> Option<Rect> {
        let (dx, dy) = (to.0 - from.0, to.1 - from.1);
        let len = dx.hypot(dy);
        if len.is_nan() || len <= 0.0 {
            return None;
        }
        Some(Rect {
            cx: 0.5 * (from.0 + to.0),
            cy: 0.5 * (from.1 + to.1),
            half_x: 0.5 * (len + thickness),
            half_y: 0.5 * thickness,
            yaw: dy.atan2(dx),
        })
    }

    /// A point in the rectangle's own frame (origin at its centre, x along `half_x`).
    fn local(&self, x: f64, y: f64) -> (f64, f64) {
        let (s, c) = self.yaw.sin_cos();
        let (dx, dy) = (x - self.cx, y - self.cy);
        (c * dx + s * dy, -s * dx + c * dy)
    }

    /// Whether a point lies inside (edges included).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let (lx, ly) = self.local(x, y);
        lx.abs() <= self.half_x && ly.abs() <= self.half_y
    }

    /// Distance from a point to the rectangle; 0 inside.
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        let (lx, ly) = self.local(x, y);
        let ex = (lx.abs() - self.half_x).max(0.0);
        let ey = (ly.abs() - self.half_y).max(0.0);
        ex.hypot(ey)
    }

    /// The four corners, counter-clockwise, in the map frame.
    pub fn corners(&self) -> [(f64, f64); 4] {
        let (s, c) = self.yaw.sin_cos();
        let at = |lx: f64, ly: f64| (self.cx + c * lx - s * ly, self.cy + s * lx + c * ly);
        let (hx, hy) = (self.half_x, self.half_y);
        [at(-hx, -hy), at(hx, -hy), at(hx, hy), at(-hx, hy)]
    }
}

/// Distance from point `p` to the segment `a`–`b`.
pub fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (abx, aby) = (b.0 - a.0, b.1 - a.1);
    let len2 = abx * abx + aby * aby;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * abx + (p.1 - a.1) * aby) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p.0 - a.0 - t * abx).hypot(p.1 - a.1 - t * aby)
}

/// The z component of `(b − a) × (c − a)`: positive when `a, b, c` turn left.
fn cross(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> f64 {
    (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
}

/// Checks that `points` form a convex polygon and returns its vertices
/// counter-clockwise, with collinear and repeated vertices dropped.
/// The error says what is wrong (too few points, not convex, no area).
pub fn convex_ccw(points: &[(f64, f64)]) -> Result<Vec<(f64, f64)>, String> {
    if points.len() < 3 {
        return Err(format!(
            "a polygon needs at least 3 points, got {}",
            points.len()
        ));
    }
    let scale = points
        .iter()
        .fold(0.0_f64, |m, p| m.max(p.0.abs()).max(p.1.abs()))
        .max(1.0);
    let eps = 1e-12 * scale * scale;
    // Drop vertices that do not turn (repeats, points on an edge), until none is left.
    let mut pts: Vec<(f64, f64)> = points.to_vec();
    loop {
        let n = pts.len();
        if n < 3 {
            return Err("the polygon has no area (all points on one line)".into());
        }
        match (0..n).find(|&i| cross(pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]).abs() <= eps) {
            Some(i) => {
                pts.remove(i);
            }
            None => break,
        }
    }
    let n = pts.len();
    let turns: Vec<f64> = (0..n)
        .map(|i| cross(pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]))
        .collect();
    let left = turns.iter().all(|&t| t > 0.0);
    let right = turns.iter().all(|&t| t < 0.0);
    if !left && !right {
        return Err("the polygon is not convex".into());
    }
    // Turning the same way at every vertex still allows a star that winds twice.
    let winding: f64 = (0..n)
        .map(|i| {
            let (a, b, c) = (pts[(i + n - 1) % n], pts[i], pts[(i + 1) % n]);
            let (e1, e2) = ((b.0 - a.0, b.1 - a.1), (c.0 - b.0, c.1 - b.1));
            (e1.0 * e2.1 - e1.1 * e2.0).atan2(e1.0 * e2.0 + e1.1 * e2.1)
        })
        .sum();
    if (winding.abs() - std::f64::consts::TAU).abs() > 1e-6 {
        return Err("the polygon crosses itself".into());
    }
    if right {
        pts.reverse();
    }
    Ok(pts)
}

impl Shape {
    /// Whether a point lies inside the solid (edges included).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        match self {
            Shape::Rect(r) => r.contains(x, y),
            Shape::Polygon(pts) => {
                let n = pts.len();
                n >= 3 && (0..n).all(|i| cross(pts[i], pts[(i + 1) % n], (x, y)) >= 0.0)
            }
            Shape::Circle { cx, cy, radius } => (x - cx).hypot(y - cy) <= *radius,
        }
    }

    /// Distance from a point to the solid; 0 inside.
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        match self {
            Shape::Rect(r) => r.distance(x, y),
            Shape::Polygon(pts) => {
                if self.contains(x, y) {
                    return 0.0;
                }
                let n = pts.len();
                (0..n)
                    .map(|i| segment_distance((x, y), pts[i], pts[(i + 1) % n]))
                    .fold(f64::INFINITY, f64::min)
            }
            Shape::Circle { cx, cy, radius } => ((x - cx).hypot(y - cy) - radius).max(0.0),
        }
    }

    /// The axis-aligned box around the solid.
    pub fn aabb(&self) -> Bounds {
        let empty = Bounds {
            min_x: 0.0,
            min_y: 0.0,
            max_x: 0.0,
            max_y: 0.0,
        };
        match self {
            Shape::Rect(r) => Bounds::around(r.corners()).unwrap_or(empty),
            Shape::Polygon(pts) => Bounds::around(pts.iter().copied()).unwrap_or(empty),
            Shape::Circle { cx, cy, radius } => Bounds {
                min_x: cx - radius,
                min_y: cy - radius,
                max_x: cx + radius,
                max_y: cy + radius,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn wall_from_segment_has_caps() {
        let r = Rect::from_segment((0.0, 0.0), (0.0, 2.0), 0.1).unwrap();
        assert!(close(r.cx, 0.0) && close(r.cy, 1.0));
        assert!(close(r.half_x, 1.05) && close(r.half_y, 0.05));
        assert!(r.contains(0.0, 2.04) && !r.contains(0.0, 2.06));
        assert!(r.contains(0.049, 1.0) && !r.contains(0.051, 1.0));
        assert!(Rect::from_segment((1.0, 1.0), (1.0, 1.0), 0.1).is_none());
    }

    #[test]
    fn rotated_rect_contains_and_distance() {
        // A 2 × 1 rectangle turned by 90°: it spans x ∈ [−0.5, 0.5], y ∈ [−1, 1].
        let r = Rect {
            cx: 0.0,
            cy: 0.0,
            half_x: 1.0,
            half_y: 0.5,
            yaw: std::f64::consts::FRAC_PI_2,
        };
        assert!(r.contains(0.4, 0.9) && !r.contains(0.6, 0.0));
        assert!(close(r.distance(1.5, 0.0), 1.0));
        assert!(close(r.distance(0.5 + 3.0, 1.0 + 4.0), 5.0));
        assert!(close(r.distance(0.1, 0.1), 0.0));
        let b = Shape::Rect(r).aabb();
        assert!(close(b.min_x, -0.5) && close(b.max_y, 1.0));
    }

    #[test]
    fn polygon_is_reordered_and_checked() {
        let cw = [(0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)];
        let ccw = convex_ccw(&cw).unwrap();
        assert_eq!(ccw, vec![(1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.0, 0.0)]);
        let with_midpoint = [(0.0, 0.0), (0.5, 0.0), (1.0, 0.0), (0.0, 1.0)];
        assert_eq!(convex_ccw(&with_midpoint).unwrap().len(), 3);
        assert!(convex_ccw(&[(0.0, 0.0), (1.0, 0.0)]).is_err());
        assert!(convex_ccw(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)]).is_err());
        let dart = [(0.0, 0.0), (2.0, 0.0), (1.0, 0.5), (1.0, 2.0)];
        assert!(convex_ccw(&dart).unwrap_err().contains("not convex"));
        let star: Vec<(f64, f64)> = (0..5)
            .map(|i| {
                let a = f64::from(i) * 4.0 * std::f64::consts::PI / 5.0;
                (a.cos(), a.sin())
            })
            .collect();
        assert!(convex_ccw(&star).unwrap_err().contains("crosses"));
    }

    #[test]
    fn polygon_contains_and_distance() {
        let p = Shape::Polygon(convex_ccw(&[(0.0, 0.0), (2.0, 0.0), (0.0, 2.0)]).unwrap());
        assert!(p.contains(0.5, 0.5) && p.contains(1.0, 1.0) && !p.contains(1.1, 1.1));
        assert!(close(p.distance(2.0, 2.0), 2.0_f64.sqrt()));
        assert!(close(p.distance(-1.0, 1.0), 1.0));
        assert!(close(p.distance(0.2, 0.2), 0.0));
    }

    #[test]
    fn circle_contains_and_distance() {
        let c = Shape::Circle {
            cx: 1.0,
            cy: -1.0,
            radius: 0.5,
        };
        assert!(c.contains(1.3, -1.3) && !c.contains(1.4, -1.4));
        assert!(close(c.distance(4.0, 3.0), 4.5));
        assert!(close(c.distance(1.0, -1.0), 0.0));
    }
}
