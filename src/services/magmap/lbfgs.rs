//! A short box-bounded L-BFGS minimiser for hyperparameters.
//!
//! Written here rather than taken from a crate: the models need simple box
//! bounds on a handful of log-parameters (a lower bound on the length-scale
//! is what keeps it from collapsing on dense path data), and `argmin`'s
//! L-BFGS is unconstrained, while its nalgebra backend is tied to particular
//! nalgebra releases. With at most five variables a projected L-BFGS
//! (two-loop recursion on the free variables, projection onto the box,
//! Armijo backtracking along the projected path) is about a hundred lines.

/// Stopping rules for [`minimize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LbfgsOptions {
    /// Most objective evaluations (each with its gradient).
    pub max_evals: usize,
    /// Stop when the largest projected-gradient component is below this.
    pub gtol: f64,
    /// Stop when an iteration lowers f by less than `ftol · max(1, |f|)`.
    pub ftol: f64,
    /// Number of correction pairs kept.
    pub memory: usize,
}

impl Default for LbfgsOptions {
    fn default() -> Self {
        LbfgsOptions {
            max_evals: 60,
            gtol: 1e-5,
            ftol: 1e-7,
            memory: 6,
        }
    }
}

/// The result of a minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct LbfgsResult {
    /// The best point found.
    pub x: Vec<f64>,
    /// f at `x`.
    pub f: f64,
    /// Objective evaluations used.
    pub evals: usize,
}

fn project(x: &mut [f64], lo: &[f64], hi: &[f64]) {
    for i in 0..x.len() {
        x[i] = x[i].clamp(lo[i], hi[i]);
    }
}

/// Components that sit on a bound with the gradient pushing outward.
fn active(x: &[f64], g: &[f64], lo: &[f64], hi: &[f64]) -> Vec<bool> {
    (0..x.len())
        .map(|i| (x[i] <= lo[i] && g[i] > 0.0) || (x[i] >= hi[i] && g[i] < 0.0))
        .collect()
}

/// A correction pair (s, y, 1 / sᵀy) of the L-BFGS memory.
type Correction = (Vec<f64>, Vec<f64>, f64);

/// Minimises `f` (returning the value and gradient; a non-finite value
/// counts as "too far" and makes the line search back off) over the box
/// `lo ≤ x ≤ hi`, starting from `x0` (projected onto the box first).
pub fn minimize(
    mut f: impl FnMut(&[f64]) -> (f64, Vec<f64>),
    x0: &[f64],
    lo: &[f64],
    hi: &[f64],
    opt: &LbfgsOptions,
) -> LbfgsResult {
    let n = x0.len();
    let mut x = x0.to_vec();
    project(&mut x, lo, hi);
    let (mut fx, mut g) = f(&x);
    let mut evals = 1;
    if !fx.is_finite() {
        return LbfgsResult { x, f: fx, evals };
    }
    let mut mem: Vec<Correction> = Vec::new();
    while evals < opt.max_evals {
        let act = active(&x, &g, lo, hi);
        let pg = (0..n)
            .filter(|&i| !act[i])
            .map(|i| g[i].abs())
            .fold(0.0, f64::max);
        if pg < opt.gtol {
            break;
        }
        let d = direction(&mut mem, &g, &act, pg);
        let here = (&x[..], fx, &g[..]);
        let Some((xn, fnew, gnew, s)) =
            line_search(&mut f, here, &d, (lo, hi), &mut evals, opt.max_evals)
        else {
            break;
        };
        let y: Vec<f64> = (0..n).map(|i| gnew[i] - g[i]).collect();
        remember(&mut mem, s, y, opt.memory);
        let decrease = fx - fnew;
        x = xn;
        fx = fnew;
        g = gnew;
        if decrease < opt.ftol * fx.abs().max(1.0) {
            break;
        }
    }
    LbfgsResult { x, f: fx, evals }
}

/// The search direction at gradient `g` on the free components (`act`
/// marks the held ones; `pg` is the largest free gradient component): the
/// two-loop recursion over `mem`, or, when that is not a descent direction,
/// the scaled steepest descent with `mem` cleared.
fn direction(mem: &mut Vec<Correction>, g: &[f64], act: &[bool], pg: f64) -> Vec<f64> {
    let n = act.len();
    let q = two_loop(mem, g, act, pg);
    let mut d: Vec<f64> = (0..n).map(|i| if act[i] { 0.0 } else { -q[i] }).collect();
    if dot(&d, g) >= 0.0 {
        mem.clear();
        d = (0..n)
            .map(|i| if act[i] { 0.0 } else { -g[i] / pg.max(1.0) })
            .collect();
    }
    d
}

/// The two-loop recursion on the free components: the inverse-Hessian
/// estimate of `mem` times the free part of `g` (the first step, with no
/// memory, scaled by 1 / max(1, `pg`)).
fn two_loop(mem: &[Correction], g: &[f64], act: &[bool], pg: f64) -> Vec<f64> {
    let n = act.len();
    let mut q: Vec<f64> = (0..n).map(|i| if act[i] { 0.0 } else { g[i] }).collect();
    let mut alphas = Vec::with_capacity(mem.len());
    for (s, y, rho) in mem.iter().rev() {
        let a = rho * dot(s, &q);
        for i in 0..n {
            q[i] -= a * y[i];
        }
        alphas.push(a);
    }
    let gamma = mem
        .last()
        .map(|(s, y, _)| dot(s, y) / dot(y, y))
        .unwrap_or_else(|| 1.0 / pg.max(1.0));
    for v in q.iter_mut() {
        *v *= gamma;
    }
    for ((s, y, rho), a) in mem.iter().zip(alphas.iter().rev()) {
        let b = rho * dot(y, &q);
        for i in 0..n {
            q[i] += (a - b) * s[i];
        }
    }
    q
}

/// A point the line search accepted: the point, its value and gradient,
/// and the step that reached it.
type Accepted = (Vec<f64>, f64, Vec<f64>, Vec<f64>);

/// Armijo backtracking from `x` (value `fx`, gradient `g`) along `d`,
/// projected onto the box `(lo, hi)`, halving the step up to 30 times
/// while `evals` is below `max_evals`: the accepted point, its value and
/// gradient, and the step taken, or `None`.
fn line_search<F: FnMut(&[f64]) -> (f64, Vec<f64>)>(
    f: &mut F,
    (x, fx, g): (&[f64], f64, &[f64]),
    d: &[f64],
    (lo, hi): (&[f64], &[f64]),
    evals: &mut usize,
    max_evals: usize,
) -> Option<Accepted> {
    let n = x.len();
    let mut t = 1.0;
    for _ in 0..30 {
        if *evals >= max_evals {
            break;
        }
        let mut xn: Vec<f64> = (0..n).map(|i| x[i] + t * d[i]).collect();
        project(&mut xn, lo, hi);
        let step: Vec<f64> = (0..n).map(|i| xn[i] - x[i]).collect();
        let (fnew, gnew) = f(&xn);
        *evals += 1;
        if fnew.is_finite() && fnew <= fx + 1e-4 * dot(g, &step) {
            return Some((xn, fnew, gnew, step));
        }
        t *= 0.5;
    }
    None
}

/// Keeps the pair (s, y) if its curvature sᵀy is positive enough, dropping
/// the oldest pair when `mem` holds `memory` of them.
fn remember(mem: &mut Vec<Correction>, s: Vec<f64>, y: Vec<f64>, memory: usize) {
    let sy = dot(&s, &y);
    if sy > 1e-12 * dot(&y, &y).max(1e-300) {
        if mem.len() == memory {
            mem.remove(0);
        }
        mem.push((s, y, 1.0 / sy));
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
