//! Box-constrained Levenberg–Marquardt as an argmin [`Solver`].
//!
//! argmin 0.11 has neither Levenberg–Marquardt nor bounds for Gauss–Newton,
//! so this is the projected variant: at each iteration the variables sitting
//! on a bound whose gradient points outward are held (the active set), the
//! damped normal equations (JᵀJ + λ·D)δ = −Jᵀr are solved for the others
//! (D: the running maximum of diag JᵀJ, Moré 1978's scaling), and the trial
//! point is projected onto the box. The damping follows Nielsen (1999):
//! λ ← λ·max(1/3, 1 − (2ρ − 1)³) after a successful step, λ ← λ·ν, ν ← 2ν
//! after a failed one, with ρ the ratio of actual to predicted decrease.
//!
//! It works on any problem giving real residuals ([`Operator`]) and their
//! Jacobian ([`Jacobian`]) as nalgebra vectors and matrices. The argmin cost
//! is the plain sum of squares ‖r‖².

use crate::cancel::Cancel;
use argmin::core::{
    Error, IterState, Jacobian, Operator, Problem, Solver, State, TerminationReason,
    TerminationStatus, KV,
};
use nalgebra::{DMatrix, DVector};

/// The argmin state this solver runs on.
pub type LmState = IterState<DVector<f64>, (), DMatrix<f64>, (), DVector<f64>, f64>;

/// Projected Levenberg–Marquardt on the box `lower ≤ x ≤ upper`.
#[derive(Debug, Clone)]
pub struct BoundedLevenbergMarquardt {
    lower: DVector<f64>,
    upper: DVector<f64>,
    /// Stop when an accepted step lowers ‖r‖² by less than this fraction.
    pub ftol: f64,
    /// Stop when the step is below this, in every coordinate.
    pub xtol: f64,
    lambda: f64,
    nu: f64,
    scale: DVector<f64>,
    jacobian: DMatrix<f64>,
    gradient: DVector<f64>,
    normal: DMatrix<f64>,
    exit: Option<&'static str>,
    /// Checked at every iteration: once set, the solver stops.
    cancel: Cancel,
}

impl BoundedLevenbergMarquardt {
    /// A solver on the box [lower, upper] (equal lengths, lower < upper).
    pub fn new(lower: DVector<f64>, upper: DVector<f64>) -> Self {
        let n = lower.len();
        BoundedLevenbergMarquardt {
            lower,
            upper,
            ftol: 1e-13,
            xtol: 1e-13,
            lambda: 1e-3,
            nu: 2.0,
            scale: DVector::zeros(n),
            jacobian: DMatrix::zeros(0, n),
            gradient: DVector::zeros(n),
            normal: DMatrix::zeros(n, n),
            exit: None,
            cancel: Cancel::never(),
        }
    }

    /// The solver stopping at its next iteration once `cancel` is set (its
    /// caller tells a cancelled run by the flag, not by the exit reason).
    pub fn with_cancel(mut self, cancel: Cancel) -> Self {
        self.cancel = cancel;
        self
    }

    /// Why the solver stopped on its own, if it did.
    pub fn exit_reason(&self) -> Option<&'static str> {
        self.exit
    }

    fn project(&self, x: &DVector<f64>) -> DVector<f64> {
        x.zip_zip_map(&self.lower, &self.upper, |v, lo, hi| v.clamp(lo, hi))
    }

    fn project_mut(&self, x: &mut DVector<f64>) {
        x.zip_zip_apply(&self.lower, &self.upper, |v, lo, hi| *v = v.clamp(lo, hi));
    }

    fn linearise<O>(
        &mut self,
        problem: &mut Problem<O>,
        x: &DVector<f64>,
        r: &DVector<f64>,
    ) -> Result<(), Error>
    where
        O: Jacobian<Param = DVector<f64>, Jacobian = DMatrix<f64>>,
    {
        self.jacobian = problem.jacobian(x)?;
        // Into the buffers allocated once in `new` (n and n × n).
        self.jacobian.tr_mul_to(r, &mut self.gradient);
        // JᵀJ is symmetric: each off-diagonal dot product once (a·b and
        // b·a are the same sum, term by term), mirrored.
        for i in 0..self.normal.ncols() {
            for j in i..self.normal.ncols() {
                let dot = self.jacobian.column(i).dot(&self.jacobian.column(j));
                self.normal[(i, j)] = dot;
                self.normal[(j, i)] = dot;
            }
        }
        for i in 0..self.scale.len() {
            self.scale[i] = self.scale[i].max(self.normal[(i, i)]);
        }
        Ok(())
    }
}

fn sum_of_squares(r: &DVector<f64>) -> f64 {
    let s = r.norm_squared();
    if s.is_finite() {
        s
    } else {
        f64::INFINITY
    }
}

impl<O> Solver<O, LmState> for BoundedLevenbergMarquardt
where
    O: Operator<Param = DVector<f64>, Output = DVector<f64>>
        + Jacobian<Param = DVector<f64>, Jacobian = DMatrix<f64>>,
{
    fn name(&self) -> &str {
        "bounded Levenberg-Marquardt"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        mut state: LmState,
    ) -> Result<(LmState, Option<KV>), Error> {
        let start = state
            .take_param()
            .ok_or_else(|| Error::msg("bounded Levenberg-Marquardt needs a starting point"))?;
        let x = self.project(&start);
        let r = problem.apply(&x)?;
        let cost = sum_of_squares(&r);
        if !cost.is_finite() {
            self.exit = Some("the residuals are not finite at the start");
        } else {
            self.linearise(problem, &x, &r)?;
        }
        Ok((state.param(x).residuals(r).cost(cost), None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        state: LmState,
    ) -> Result<(LmState, Option<KV>), Error> {
        let x = state
            .get_param()
            .ok_or_else(|| Error::msg("no parameter in state"))?;
        let cost = state.get_cost();
        if cost == 0.0 {
            self.exit = Some("zero residual");
            return Ok((state, None));
        }
        let n = x.len();
        // Variables on a bound whose descent direction (−g) leaves the box stay put.
        let free: Vec<usize> = (0..n)
            .filter(|&i| {
                let g = self.gradient[i];
                !((x[i] <= self.lower[i] && g > 0.0) || (x[i] >= self.upper[i] && g < 0.0))
            })
            .collect();
        if free.iter().all(|&i| self.gradient[i] == 0.0) {
            self.exit = Some("projected gradient is zero");
            return Ok((state, None));
        }
        let m = free.len();
        let mut system = DMatrix::zeros(m, m);
        let mut rhs = DVector::zeros(m);
        for (a, &i) in free.iter().enumerate() {
            rhs[a] = -self.gradient[i];
            for (b, &j) in free.iter().enumerate() {
                system[(a, b)] = self.normal[(i, j)];
            }
            system[(a, a)] += self.lambda * self.scale[i].max(f64::MIN_POSITIVE);
        }
        let Some(cholesky) = system.cholesky() else {
            self.lambda *= self.nu;
            self.nu *= 2.0;
            return Ok((state, None));
        };
        let delta = cholesky.solve(&rhs);
        let mut trial = x.clone();
        for (a, &i) in free.iter().enumerate() {
            trial[i] += delta[a];
        }
        self.project_mut(&mut trial);
        let step = &trial - x;
        if step.amax() <= self.xtol {
            self.exit = Some("step below xtol");
            return Ok((state, None));
        }
        let r_trial = problem.apply(&trial)?;
        let cost_trial = sum_of_squares(&r_trial);
        // ‖r + J·step‖² = cost + 2gᵀstep + stepᵀ(JᵀJ)step.
        let predicted = -(2.0 * self.gradient.dot(&step) + step.dot(&(&self.normal * &step)));
        let rho = (cost - cost_trial) / predicted;
        if cost_trial < cost && predicted > 0.0 {
            self.lambda *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
            self.nu = 2.0;
            if cost - cost_trial <= self.ftol * cost {
                self.exit = Some("relative decrease of the sum of squares below ftol");
            }
            self.linearise(problem, &trial, &r_trial)?;
            Ok((state.param(trial).residuals(r_trial).cost(cost_trial), None))
        } else {
            self.lambda *= self.nu;
            self.nu *= 2.0;
            if self.lambda > 1e32 {
                self.exit = Some("no decrease along any damped step");
            }
            Ok((state, None))
        }
    }

    fn terminate(&mut self, _state: &LmState) -> TerminationStatus {
        if self.cancel.is_cancelled() {
            return TerminationStatus::Terminated(TerminationReason::SolverExit(
                "cancelled".into(),
            ));
        }
        match self.exit {
            Some(_) => TerminationStatus::Terminated(TerminationReason::SolverConverged),
            None => TerminationStatus::NotTerminated,
        }
    }
}
