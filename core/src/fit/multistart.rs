//! The multi-start search: the bounded Levenberg–Marquardt solver run from
//! the initial values and then from each point of the Halton design, one
//! start after another; the lowest finite sum of squares wins, ties going to
//! the earliest start (so the result is the same bit for bit on every run).
//!
//! It runs on any [`SearchProblem`]: the log error of one FRF
//! ([`LogError`]) and the stacked log errors of a joint fit over conditions
//! ([`super::joint`]) go through this one search and this one solver.

use super::residual::LogError;
use super::solver::BoundedLevenbergMarquardt;
use super::{starts, FitError, FitOptions};
use crate::cancel::Cancel;
use crate::simulate::stability::check_characteristic;
use argmin::core::{Executor, Jacobian, Operator, State};
use nalgebra::{DMatrix, DVector};

/// A least-squares problem the multi-start search can run: real residuals
/// and their Jacobian in normalised coordinates x ∈ [0, 1]ⁿ, the map between
/// x and the full parameter vector p (fixed entries included), and the
/// closed-loop stability check of the stable-optimum rule at p.
pub(crate) trait SearchProblem:
    Operator<Param = DVector<f64>, Output = DVector<f64>>
    + Jacobian<Param = DVector<f64>, Jacobian = DMatrix<f64>>
    + Clone
{
    /// Number of free (normalised) coordinates.
    fn dimension(&self) -> usize;
    /// The full parameter vector for normalised coordinates x.
    fn parameters(&self, x: &[f64]) -> Vec<f64>;
    /// Normalised coordinates of a full parameter vector.
    fn normalised(&self, p: &[f64]) -> Vec<f64>;
    /// Why the closed loop at p is not stable, or None when it is.
    fn instability(&self, p: &[f64]) -> Option<String>;
}

impl SearchProblem for LogError<'_> {
    fn dimension(&self) -> usize {
        self.free.len()
    }
    fn parameters(&self, x: &[f64]) -> Vec<f64> {
        LogError::parameters(self, x)
    }
    fn normalised(&self, p: &[f64]) -> Vec<f64> {
        LogError::normalised(self, p)
    }
    fn instability(&self, p: &[f64]) -> Option<String> {
        instability(self, p)
    }
}

/// The outcome of one start.
#[derive(Clone)]
struct StartResult {
    x: Vec<f64>,
    sum_of_squares: f64,
    iterations: u64,
    evaluations: u64,
    jacobian_evaluations: u64,
    termination: String,
}

/// The best of the starts, with the work summed over all of them.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Optimum {
    /// Every parameter (fixed ones at their values) at the optimum.
    pub p: Vec<f64>,
    /// Index of the start that found it (0: the initial values).
    pub best_start: usize,
    pub termination: String,
    pub starts_run: usize,
    pub iterations: u64,
    pub evaluations: u64,
    pub jacobian_evaluations: u64,
}

/// Why the closed loop of `problem`'s model at `p` is not asymptotically
/// stable (the simulator's check of the family's characteristic equation),
/// or None when it is.
pub(crate) fn instability(problem: &LogError<'_>, p: &[f64]) -> Option<String> {
    check_characteristic(&problem.model.characteristic(p, &problem.body))
        .err()
        .map(|e| e.to_string())
}

fn run_start<P: SearchProblem>(
    problem: P,
    start: Vec<f64>,
    max_iterations: u64,
    cancel: &Cancel,
) -> Result<StartResult, FitError> {
    let n = start.len();
    let solver = BoundedLevenbergMarquardt::new(DVector::zeros(n), DVector::from_element(n, 1.0))
        .with_cancel(cancel.clone());
    let result = Executor::new(problem, solver)
        .configure(|state| {
            state
                .param(DVector::from_vec(start))
                .max_iters(max_iterations)
        })
        .timer(false)
        .run()
        .map_err(|e| FitError::Solver(e.to_string()))?;
    // The solver stops at its next iteration once the flag is set.
    cancel.check()?;
    let state = result.state();
    // The solver only moves to points that lower the cost, so the current
    // point is the best one.
    let x = state
        .get_param()
        .ok_or(FitError::NoResult)?
        .as_slice()
        .to_vec();
    let termination = match result.solver().exit_reason() {
        Some(reason) => format!("converged: {reason}"),
        None => state
            .get_termination_reason()
            .map_or("not terminated".into(), |r| r.text().to_owned()),
    };
    let counts = &result.problem().counts;
    Ok(StartResult {
        x,
        sum_of_squares: state.get_cost(),
        iterations: state.get_iter(),
        evaluations: counts.get("operator_count").copied().unwrap_or(0),
        jacobian_evaluations: counts.get("jacobian_count").copied().unwrap_or(0),
        termination,
    })
}

/// Every start of `options` on `problem`, the first at the full parameter
/// vector `initial`; with no free parameter, `template` (the fixed values)
/// itself.
pub(crate) fn multi_start<P: SearchProblem>(
    problem: &P,
    initial: &[f64],
    template: &[f64],
    options: &FitOptions,
    cancel: &Cancel,
) -> Result<Optimum, FitError> {
    if problem.dimension() == 0 {
        return Ok(Optimum {
            p: template.to_vec(),
            best_start: 0,
            termination: "every parameter fixed: nothing to fit".to_owned(),
            starts_run: 0,
            iterations: 0,
            evaluations: 0,
            jacobian_evaluations: 0,
        });
    }
    // The best start overall, and the best whose closed loop is stable.
    let mut best: Option<(usize, StartResult)> = None;
    let mut best_stable: Option<(usize, StartResult)> = None;
    let (mut iterations, mut evaluations, mut jacobian_evaluations) = (0, 0, 0);
    // The initial values, then the Halton design, generated one by one.
    let start_points = std::iter::once(problem.normalised(initial))
        .chain(starts::halton_points(problem.dimension()))
        .take(options.starts);
    let mut starts_run = 0;
    for (index, start) in start_points.enumerate() {
        cancel.check()?;
        starts_run += 1;
        let outcome = run_start(problem.clone(), start, options.max_iterations, cancel)?;
        iterations += outcome.iterations;
        evaluations += outcome.evaluations;
        jacobian_evaluations += outcome.jacobian_evaluations;
        let better = |current: &Option<(usize, StartResult)>| match current {
            None => outcome.sum_of_squares.is_finite(),
            Some((_, current)) => outcome.sum_of_squares < current.sum_of_squares,
        };
        // The stability check only where it could change the choice.
        if !options.allow_unstable
            && better(&best_stable)
            && problem
                .instability(&problem.parameters(&outcome.x))
                .is_none()
        {
            best_stable = Some((index, outcome.clone()));
        }
        if better(&best) {
            best = Some((index, outcome));
        }
    }
    // The best stable optimum; when no start reached one, the best overall
    // (the report says it is unstable).
    let (best_start, outcome) = best_stable.or(best).ok_or(FitError::NotFiniteAtAnyStart)?;
    Ok(Optimum {
        p: problem.parameters(&outcome.x),
        best_start,
        termination: outcome.termination,
        starts_run,
        iterations,
        evaluations,
        jacobian_evaluations,
    })
}
