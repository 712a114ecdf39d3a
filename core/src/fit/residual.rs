//! The weighted complex log error of eq. 4 and its derivatives.
//!
//! r(f) = sqrt(γ²(f)/(1 + f)) · log(H_exp(f)/H_est(f, p)) with the principal
//! complex logarithm: real part ln|H_exp/H_est|, imaginary part the phase
//! difference wrapped to (−π, π]. Eq. 4's ε(f) is |r(f)|, so the solver's 2N
//! real residuals (Re r, Im r) have the same sum of squares as εᵀε.
//!
//! The solver works in normalised coordinates: each free parameter is
//! x ∈ [0, 1] with p = lower + x·(upper − lower), so that one damping and one
//! step tolerance fit every parameter whatever its unit.

use super::FrfSample;
use crate::anthropometrics::Body;
use crate::model::Model;
use argmin::core::{Error, Jacobian, Operator};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::cell::RefCell;

/// The fit problem on the frequencies of the band.
#[derive(Clone)]
pub(crate) struct LogError<'a> {
    pub model: &'a dyn Model,
    pub body: Body,
    pub frequencies_hz: Vec<f64>,
    /// The model output ([`Model::outputs`]) each point measures: all 0 but
    /// for a fit of several FRFs at once ([`super::fit_outputs`]).
    pub outputs: Vec<usize>,
    pub measured: Vec<Complex64>,
    /// |H_exp| per frequency, computed once rather than in every evaluation.
    measured_modulus: Vec<f64>,
    /// sqrt(γ²/(1 + f)) per frequency.
    pub weights: Vec<f64>,
    /// Every parameter; the free ones are overwritten from x.
    pub template: Vec<f64>,
    pub free: Vec<usize>,
    pub lower: Vec<f64>,
    pub span: Vec<f64>,
    /// The point of the last [`Operator::apply`] and the Jacobian there.
    /// The solver asks for the Jacobian only at the point it has just
    /// evaluated and accepted, and H and ∂H/∂p share every loop term, so
    /// `apply` computes both in one pass and `jacobian` takes them.
    last_linearisation: RefCell<Option<(DVector<f64>, DMatrix<f64>)>>,
}

/// log(a/b) on the principal branch, without forming the quotient, given |a|.
fn log_ratio(a: Complex64, a_modulus: f64, b: Complex64) -> Complex64 {
    Complex64::new((a_modulus / b.norm()).ln(), (a * b.conj()).arg())
}

impl<'a> LogError<'a> {
    /// The problem on the points `band`, with every parameter taken from
    /// `template` except the `free` ones, which range over [lower, upper]
    /// (full-length bounds, indexed like `template`).
    pub fn new(
        model: &'a dyn Model,
        body: Body,
        band: &[&FrfSample],
        template: Vec<f64>,
        free: Vec<usize>,
        lower: &[f64],
        upper: &[f64],
    ) -> Self {
        LogError {
            model,
            body,
            frequencies_hz: band.iter().map(|p| p.f_hz).collect(),
            outputs: vec![0; band.len()],
            measured: band.iter().map(|p| p.h).collect(),
            measured_modulus: band.iter().map(|p| p.h.norm()).collect(),
            weights: band
                .iter()
                .map(|p| (p.coherence / (1.0 + p.f_hz)).sqrt())
                .collect(),
            template,
            lower: free.iter().map(|&i| lower[i]).collect(),
            span: free.iter().map(|&i| upper[i] - lower[i]).collect(),
            free,
            last_linearisation: RefCell::new(None),
        }
    }

    /// The problem over several FRFs, one per model output: `bands[k]` are
    /// the points of output k, stacked in that order.
    pub fn with_outputs(
        model: &'a dyn Model,
        body: Body,
        bands: &[Vec<&FrfSample>],
        template: Vec<f64>,
        free: Vec<usize>,
        lower: &[f64],
        upper: &[f64],
    ) -> Self {
        let stacked: Vec<&FrfSample> = bands.iter().flatten().copied().collect();
        let mut problem = LogError::new(model, body, &stacked, template, free, lower, upper);
        problem.outputs = bands
            .iter()
            .enumerate()
            .flat_map(|(k, band)| std::iter::repeat_n(k, band.len()))
            .collect();
        problem
    }

    /// The full parameter vector for normalised free coordinates x.
    pub fn parameters(&self, x: &[f64]) -> Vec<f64> {
        let mut p = self.template.clone();
        for (k, &i) in self.free.iter().enumerate() {
            p[i] = self.lower[k] + x[k] * self.span[k];
        }
        p
    }

    /// Normalised coordinates of a full parameter vector.
    pub fn normalised(&self, p: &[f64]) -> Vec<f64> {
        self.free
            .iter()
            .enumerate()
            .map(|(k, &i)| (p[i] - self.lower[k]) / self.span[k])
            .collect()
    }

    /// The 2N real residuals (Re r₁, Im r₁, Re r₂, …) and their Jacobian
    /// (2N × free) with column j multiplied by `column_scale[j]`:
    /// ∂r/∂p = −w·(∂H/∂p)/H, one model evaluation per frequency.
    pub(super) fn linearise(
        &self,
        p: &[f64],
        column_scale: &[f64],
    ) -> (DVector<f64>, DMatrix<f64>) {
        let n = self.frequencies_hz.len();
        let mut gradient = vec![Complex64::new(0.0, 0.0); p.len()];
        let mut residuals = DVector::zeros(2 * n);
        let mut jacobian = DMatrix::zeros(2 * n, self.free.len());
        for (k, ((&f, &h_exp), (&w, &h_exp_modulus))) in self
            .frequencies_hz
            .iter()
            .zip(&self.measured)
            .zip(self.weights.iter().zip(&self.measured_modulus))
            .enumerate()
        {
            let h = self.model.output_response_gradient(
                self.outputs[k],
                f,
                p,
                &self.body,
                &mut gradient,
            );
            let r = w * log_ratio(h_exp, h_exp_modulus, h);
            residuals[2 * k] = r.re;
            residuals[2 * k + 1] = r.im;
            let factor = -w / h;
            for (j, (&i, &scale)) in self.free.iter().zip(column_scale).enumerate() {
                let d = factor * gradient[i];
                jacobian[(2 * k, j)] = d.re * scale;
                jacobian[(2 * k + 1, j)] = d.im * scale;
            }
        }
        (residuals, jacobian)
    }

    /// The problem with eq. 4's coherence taken at the model `p` instead of
    /// as measured: γ_m² = |H_m|²/(|H_m|² + q̂) with q̂ = |H_exp|²(1 − γ²)/γ²
    /// the point's noise-to-stimulus power ratio. The measured γ² is high
    /// exactly where the cycle mean, and so |H_exp|, happens to lie high, so
    /// weights from it pull the gain up where the coherence is low; q̂ is
    /// the cycles' scatter about their mean, which for Gaussian remnant does
    /// not depend on the mean (docs/joint-fit.md measures the bias and its
    /// removal). A point of zero coherence keeps weight 0.
    pub fn with_coherence_at_model(&self, p: &[f64]) -> Self {
        let mut problem = self.clone();
        for (k, w) in problem.weights.iter_mut().enumerate() {
            let f = self.frequencies_hz[k];
            let coherence = *w * *w * (1.0 + f);
            if coherence <= 0.0 {
                continue;
            }
            let q = self.measured_modulus[k].powi(2) * (1.0 - coherence) / coherence;
            let model = self
                .model
                .output_response(self.outputs[k], f, p, &self.body)
                .norm_sqr();
            *w = (model / (model + q) / (1.0 + f)).sqrt();
        }
        *problem.last_linearisation.borrow_mut() = None;
        problem
    }

    /// The 2N real residuals (Re r₁, Im r₁, Re r₂, …) and their Jacobian
    /// (2N × free) in physical units: the Jᵣ of the residual covariance.
    pub fn real_jacobian(&self, p: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
        self.linearise(p, &vec![1.0; self.free.len()])
    }
}

/// ε of eq. 4 and its Jacobian ∂ε/∂p (N × free, physical units), the J of
/// eq. 7, from the real residuals and Jacobian of [`LogError::real_jacobian`].
/// ∂|r|/∂p = Re(conj(r)·∂r/∂p)/|r|; where r = 0 exactly the modulus has no
/// derivative and the row is left zero.
pub(crate) fn epsilon_jacobian(
    real_residuals: &DVector<f64>,
    real_jacobian: &DMatrix<f64>,
) -> (DVector<f64>, DMatrix<f64>) {
    let n = real_residuals.len() / 2;
    let columns = real_jacobian.ncols();
    let mut epsilon = DVector::zeros(n);
    let mut jacobian = DMatrix::zeros(n, columns);
    for k in 0..n {
        let r = Complex64::new(real_residuals[2 * k], real_residuals[2 * k + 1]);
        let modulus = r.norm();
        epsilon[k] = modulus;
        if modulus > 0.0 {
            for j in 0..columns {
                let d = Complex64::new(real_jacobian[(2 * k, j)], real_jacobian[(2 * k + 1, j)]);
                jacobian[(k, j)] = (r.conj() * d).re / modulus;
            }
        }
    }
    (epsilon, jacobian)
}

fn same_point(a: &DVector<f64>, b: &DVector<f64>) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b.iter())
            .all(|(u, v)| u.to_bits() == v.to_bits())
}

impl Operator for LogError<'_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;

    /// The 2N real residuals (Re r₁, Im r₁, Re r₂, …).
    fn apply(&self, x: &DVector<f64>) -> Result<DVector<f64>, Error> {
        let (residuals, jacobian) = self.linearise(&self.parameters(x.as_slice()), &self.span);
        *self.last_linearisation.borrow_mut() = Some((x.clone(), jacobian));
        Ok(residuals)
    }
}

impl Jacobian for LogError<'_> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;

    /// ∂(Re r, Im r)/∂x, 2N × free, in normalised coordinates
    /// (∂p/∂x = span).
    fn jacobian(&self, x: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
        match self.last_linearisation.borrow_mut().take() {
            Some((at, jacobian)) if same_point(&at, x) => Ok(jacobian),
            _ => Ok(self.linearise(&self.parameters(x.as_slice()), &self.span).1),
        }
    }
}
