//! Two-parameter continuation of Hopf points with the standard extended system, and detection and
//! location of the codimension-two points on the curve: Bautin (generalised Hopf, GH),
//! Bogdanov–Takens (BT) and zero-Hopf (ZH).
//!
//! Unknowns `u = (x, v_r, v_i, ω, α₁, α₂)` ∈ R^{3n+3}, equations (Kuznetsov, *Elements*,
//! §10.3.1; Govaerts 2000, §4.2)
//!
//! ```text
//! F(x, α)          = 0        (n)
//! A v_r + ω v_i    = 0        (n)      A v = iω v with v = v_r + i v_i, A = F_x(x, α)
//! A v_i − ω v_r    = 0        (n)
//! Re⟨c, v⟩ − 1     = 0        (1)      c = v₀ at the start: fixes the length and phase of v
//! Im⟨c, v⟩         = 0        (1)
//! ```
//!
//! The Jacobian is assembled from the model's Jacobian, its second derivative (`∂(A v)/∂x · ξ =
//! B(v, ξ)`) and central differences of `A` in the two parameters. The curve passes folds in
//! either parameter (it is followed by PALC in the full space of unknowns).
//!
//! Test functions along the curve:
//! * GH: `ψ = l1(x, α)`, the first Lyapunov coefficient ([`crate::equilibria::normal_form`]); at the located
//!   zero the second coefficient l2 is computed (with D and E by differences of the model's
//!   third derivative, [`FiniteDifferenceHigher`]);
//! * BT: `ψ = ω` (the pair ±iω collides at 0);
//! * ZH: `ψ = det A` (= ω²·Π of the other eigenvalues: a real eigenvalue crosses 0).

use crate::core::error::ContinuationError;
use crate::core::palc::{
    continue_curve_observed, keep_going, ContinuationLog, ContinuationObserver,
    ContinuationProblem, ContinuationSettings, CurvePoint,
};
use crate::equilibria::normal_form::{
    first_lyapunov, hopf_eigenvectors, second_lyapunov, FiniteDifferenceHigher, HigherDerivatives,
    SecondLyapunov,
};
use num_complex::Complex64;
use prv_model::VectorField;

/// The standard extended system for Hopf points of `model` in the parameters `index`.
pub struct HopfCurveProblem<'a, M: ?Sized> {
    model: &'a M,
    params: Vec<f64>,
    index: Vec<usize>,
    c: Vec<Complex64>,
    /// Append the Bautin condition l1(x, α) = 0 (three free parameters).
    bautin: bool,
}

impl<'a, M: VectorField + ?Sized> HopfCurveProblem<'a, M> {
    /// The problem at the Hopf point `x` of `model` at `params`, free parameters `names`, and the
    /// initial unknowns `u₀` (from the critical eigenvector, normalised by ⟨q, q⟩ = 1).
    pub fn new(
        model: &'a M,
        x: &[f64],
        params: &[f64],
        names: [&str; 2],
    ) -> Result<(Self, Vec<f64>), ContinuationError> {
        Self::with_parameters(model, x, params, &names, false)
    }

    /// The extended system with the free parameters `names` (two for a Hopf curve; three with
    /// `bautin`, which appends the equation `l1(x, α) = 0` for a curve of Bautin points).
    pub fn with_parameters(
        model: &'a M,
        x: &[f64],
        params: &[f64],
        names: &[&str],
        bautin: bool,
    ) -> Result<(Self, Vec<f64>), ContinuationError> {
        model.check_parameters(params)?;
        let index = names
            .iter()
            .map(|nm| model.parameter_index(nm))
            .collect::<Result<Vec<_>, _>>()?;
        if index.len() != 2 + usize::from(bautin) {
            return Err(ContinuationError::InvalidInput(format!(
                "{} free parameters given, {} needed",
                index.len(),
                2 + usize::from(bautin)
            )));
        }
        if (1..index.len()).any(|i| index[..i].contains(&index[i])) {
            return Err(ContinuationError::InvalidInput(
                "the free parameters must differ".into(),
            ));
        }
        let n = model.dim();
        if x.len() != n {
            return Err(ContinuationError::InvalidInput(format!(
                "x has length {}, expected {n}",
                x.len()
            )));
        }
        let eig = hopf_eigenvectors(model, x, params)?;
        let mut u = x.to_vec();
        u.extend(eig.q.iter().map(|z| z.re));
        u.extend(eig.q.iter().map(|z| z.im));
        u.push(eig.omega);
        u.extend(index.iter().map(|&i| params[i]));
        Ok((
            HopfCurveProblem {
                model,
                params: params.to_vec(),
                index,
                c: eig.q,
                bautin,
            },
            u,
        ))
    }

    /// The full parameter vector at `u`.
    pub fn params_at(&self, u: &[f64]) -> Vec<f64> {
        let n = self.model.dim();
        let mut p = self.params.clone();
        for (k, &i) in self.index.iter().enumerate() {
            p[i] = u[3 * n + 1 + k];
        }
        p
    }

    fn l1_at(&self, u: &[f64]) -> f64 {
        let n = self.model.dim();
        first_lyapunov(self.model, &u[..n], &self.params_at(u)).map_or(f64::NAN, |nf| nf.l1)
    }
}

impl<M: VectorField + ?Sized> ContinuationProblem for HopfCurveProblem<'_, M> {
    fn equations(&self) -> usize {
        3 * self.model.dim() + 2 + usize::from(self.bautin)
    }

    fn residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        let n = self.model.dim();
        let (x, vr, vi, w) = (&u[..n], &u[n..2 * n], &u[2 * n..3 * n], u[3 * n]);
        let p = self.params_at(u);
        self.model.rhs(x, &p, &mut out[..n]);
        let mut a = vec![0.0; n * n];
        self.model.jacobian(x, &p, &mut a);
        for i in 0..n {
            let (mut avr, mut avi) = (0.0, 0.0);
            for j in 0..n {
                avr += a[i * n + j] * vr[j];
                avi += a[i * n + j] * vi[j];
            }
            out[n + i] = avr + w * vi[i];
            out[2 * n + i] = avi - w * vr[i];
        }
        // ⟨c, v⟩ = Σ conj(c) v = Σ (c_r − i c_i)(v_r + i v_i)
        let (mut re, mut im) = (0.0, 0.0);
        for j in 0..n {
            re += self.c[j].re * vr[j] + self.c[j].im * vi[j];
            im += self.c[j].re * vi[j] - self.c[j].im * vr[j];
        }
        out[3 * n] = re - 1.0;
        out[3 * n + 1] = im;
        if self.bautin {
            out[3 * n + 2] = self.l1_at(u);
        }
        Ok(())
    }

    fn jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        let n = self.model.dim();
        let nk = self.index.len();
        let nu = 3 * n + 1 + nk;
        let (x, vr, vi, w) = (&u[..n], &u[n..2 * n], &u[2 * n..3 * n], u[3 * n]);
        let p = self.params_at(u);
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut a = vec![0.0; n * n];
        self.model.jacobian(x, &p, &mut a);
        let np = p.len();
        let mut fp = vec![0.0; n * np];
        self.model.param_jacobian(x, &p, &mut fp);
        // ∂(A v)/∂α_k by central differences of the Jacobian
        let mut dav = vec![[vec![0.0; n], vec![0.0; n]]; nk];
        for (k, &ik) in self.index.iter().enumerate() {
            let h = f64::EPSILON.cbrt() * p[ik].abs().max(1.0);
            let (mut jp, mut jm) = (vec![0.0; n * n], vec![0.0; n * n]);
            let mut pp = p.clone();
            pp[ik] = p[ik] + h;
            self.model.jacobian(x, &pp, &mut jp);
            pp[ik] = p[ik] - h;
            self.model.jacobian(x, &pp, &mut jm);
            for i in 0..n {
                for j in 0..n {
                    let d = (jp[i * n + j] - jm[i * n + j]) / (2.0 * h);
                    dav[k][0][i] += d * vr[j];
                    dav[k][1][i] += d * vi[j];
                }
            }
        }
        let mut e = vec![0.0; n];
        let (mut br, mut bi) = (vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            e.iter_mut().for_each(|v| *v = 0.0);
            e[j] = 1.0;
            self.model.second_derivative(x, &p, vr, &e, &mut br);
            self.model.second_derivative(x, &p, vi, &e, &mut bi);
            for i in 0..n {
                out[(n + i) * nu + j] = br[i];
                out[(2 * n + i) * nu + j] = bi[i];
            }
        }
        for i in 0..n {
            for j in 0..n {
                out[i * nu + j] = a[i * n + j];
                out[(n + i) * nu + n + j] = a[i * n + j];
                out[(2 * n + i) * nu + 2 * n + j] = a[i * n + j];
            }
            out[(n + i) * nu + 2 * n + i] = w;
            out[(2 * n + i) * nu + n + i] = -w;
            out[(n + i) * nu + 3 * n] = vi[i];
            out[(2 * n + i) * nu + 3 * n] = -vr[i];
            for k in 0..nk {
                out[i * nu + 3 * n + 1 + k] = fp[i * np + self.index[k]];
                out[(n + i) * nu + 3 * n + 1 + k] = dav[k][0][i];
                out[(2 * n + i) * nu + 3 * n + 1 + k] = dav[k][1][i];
            }
        }
        for j in 0..n {
            out[3 * n * nu + n + j] = self.c[j].re;
            out[3 * n * nu + 2 * n + j] = self.c[j].im;
            out[(3 * n + 1) * nu + n + j] = -self.c[j].im;
            out[(3 * n + 1) * nu + 2 * n + j] = self.c[j].re;
        }
        if self.bautin {
            // ∂l1/∂x and ∂l1/∂α by central differences (l1 does not depend on v, ω)
            let row = (3 * n + 2) * nu;
            let mut v = u.to_vec();
            let cols: Vec<usize> = (0..n).chain(3 * n + 1..3 * n + 1 + nk).collect();
            for c in cols {
                let h = f64::EPSILON.cbrt() * u[c].abs().max(1.0);
                v[c] = u[c] + h;
                let lp = self.l1_at(&v);
                v[c] = u[c] - h;
                let lm = self.l1_at(&v);
                v[c] = u[c];
                out[row + c] = (lp - lm) / (2.0 * h);
            }
        }
        Ok(())
    }

    fn parameter_components(&self) -> Vec<usize> {
        let n = self.model.dim();
        (0..self.index.len()).map(|k| 3 * n + 1 + k).collect()
    }

    fn test_names(&self) -> Vec<&'static str> {
        if self.bautin {
            vec!["BT", "ZH"]
        } else {
            vec!["GH", "BT", "ZH"]
        }
    }

    fn test_functions(
        &self,
        u: &[f64],
        _t: &[f64],
        out: &mut [f64],
    ) -> Result<(), ContinuationError> {
        let n = self.model.dim();
        let p = self.params_at(u);
        let mut k = 0;
        if !self.bautin {
            out[0] = first_lyapunov(self.model, &u[..n], &p).map_or(f64::NAN, |nf| nf.l1);
            k = 1;
        }
        out[k] = u[3 * n];
        let mut a = vec![0.0; n * n];
        self.model.jacobian(&u[..n], &p, &mut a);
        out[k + 1] = crate::core::linalg::determinant(&a, n);
        Ok(())
    }
}

/// A point of a Hopf curve.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfCurvePoint {
    /// The equilibrium x.
    pub state: Vec<f64>,
    /// The two free parameters (α₁, α₂).
    pub params: [f64; 2],
    /// The frequency ω.
    pub omega: f64,
    /// The first Lyapunov coefficient (NaN if it could not be computed).
    pub l1: f64,
    /// ‖G‖∞ of the extended system.
    pub residual: f64,
}

/// A Bautin (generalised Hopf) point: l1 = 0 on the Hopf curve.
#[derive(Debug, Clone, PartialEq)]
pub struct BautinPoint {
    /// The point on the curve.
    pub point: HopfCurvePoint,
    /// The second Lyapunov coefficient (an error if it could not be computed).
    pub second: Result<SecondLyapunov, ContinuationError>,
}

impl BautinPoint {
    /// l2, if computed.
    pub fn l2(&self) -> Option<f64> {
        self.second.as_ref().ok().map(|s| s.l2)
    }
}

/// A codimension-two point on a Hopf curve.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Codim2Point {
    /// Generalised Hopf (Bautin): l1 = 0.
    Bautin(Box<BautinPoint>),
    /// Bogdanov–Takens: ω → 0.
    BogdanovTakens(HopfCurvePoint),
    /// Zero-Hopf (fold–Hopf): det A = 0.
    ZeroHopf(HopfCurvePoint),
}

impl Codim2Point {
    /// "GH", "BT" or "ZH".
    pub fn label(&self) -> &'static str {
        match self {
            Codim2Point::Bautin(_) => "GH",
            Codim2Point::BogdanovTakens(_) => "BT",
            Codim2Point::ZeroHopf(_) => "ZH",
        }
    }
}

/// A computed Hopf curve.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfCurve {
    /// The names of the two free parameters.
    pub parameters: [String; 2],
    /// The accepted points.
    pub points: Vec<HopfCurvePoint>,
    /// Codimension-two points, each with the index of the point before it.
    pub special: Vec<(usize, Codim2Point)>,
    /// What happened.
    pub log: ContinuationLog,
}

impl HopfCurve {
    /// The Bautin points of the curve.
    pub fn bautin_points(&self) -> impl Iterator<Item = &BautinPoint> {
        self.special.iter().filter_map(|(_, s)| match s {
            Codim2Point::Bautin(b) => Some(b.as_ref()),
            _ => None,
        })
    }
}

fn curve_point<M: VectorField + ?Sized>(
    pr: &HopfCurveProblem<'_, M>,
    c: &CurvePoint,
) -> HopfCurvePoint {
    let n = pr.model.dim();
    HopfCurvePoint {
        state: c.u[..n].to_vec(),
        params: [c.u[3 * n + 1], c.u[3 * n + 2]],
        omega: c.u[3 * n],
        l1: c.tests.first().copied().unwrap_or(f64::NAN),
        residual: c.residual,
    }
}

/// Continues the Hopf points of `model` in the two parameters `names` from the Hopf point `x` at
/// `params` (e.g. one located by [`crate::continue_equilibria`]). The initial direction is that
/// of `sign(settings.ds)` in the first parameter; `settings.bounds` bounds both parameters.
///
/// l2 at the Bautin points uses D and E by differences of the model's third derivative
/// ([`FiniteDifferenceHigher`]); [`continue_hopf_curve_with`] takes them from elsewhere.
pub fn continue_hopf_curve<M: VectorField + ?Sized>(
    model: &M,
    x: &[f64],
    params: &[f64],
    names: [&str; 2],
    settings: &ContinuationSettings,
) -> Result<HopfCurve, ContinuationError> {
    continue_hopf_curve_with(
        model,
        &FiniteDifferenceHigher(model),
        x,
        params,
        names,
        settings,
    )
}

/// [`continue_hopf_curve`] with the fourth and fifth derivatives for l2 from `higher` (e.g. a
/// model's analytic ones, or [`crate::equilibria::normal_form::RhsFiniteDifferenceHigher`]).
pub fn continue_hopf_curve_with<M: VectorField + ?Sized, H: HigherDerivatives + ?Sized>(
    model: &M,
    higher: &H,
    x: &[f64],
    params: &[f64],
    names: [&str; 2],
    settings: &ContinuationSettings,
) -> Result<HopfCurve, ContinuationError> {
    continue_hopf_curve_observed(model, higher, x, params, names, settings, &mut keep_going)
}

/// [`continue_hopf_curve_with`] with an observer called after every accepted step; `Break` ends
/// the curve there with [`ContinuationTermination::Stopped`](crate::ContinuationTermination::Stopped).
pub fn continue_hopf_curve_observed<M: VectorField + ?Sized, H: HigherDerivatives + ?Sized>(
    model: &M,
    higher: &H,
    x: &[f64],
    params: &[f64],
    names: [&str; 2],
    settings: &ContinuationSettings,
    observer: &mut dyn ContinuationObserver,
) -> Result<HopfCurve, ContinuationError> {
    let (pr, u0) = HopfCurveProblem::new(model, x, params, names)?;
    let start = crate::core::palc::initial_point(&pr, &u0, settings)?;
    let curve = continue_curve_observed(&pr, start, settings, observer)?;
    let points = curve.points.iter().map(|c| curve_point(&pr, c)).collect();
    let n = model.dim();
    let mut special = Vec::new();
    for z in &curve.zeros {
        let point = curve_point(&pr, &z.point);
        let sp = match z.test {
            0 => {
                let p = pr.params_at(&z.point.u);
                let second = second_lyapunov(model, higher, &z.point.u[..n], &p);
                Codim2Point::Bautin(Box::new(BautinPoint { point, second }))
            }
            1 => Codim2Point::BogdanovTakens(point),
            _ => Codim2Point::ZeroHopf(point),
        };
        special.push((z.after, sp));
    }
    Ok(HopfCurve {
        parameters: [names[0].to_string(), names[1].to_string()],
        points,
        special,
        log: curve.log,
    })
}

/// A point of a curve of Bautin points.
#[derive(Debug, Clone, PartialEq)]
pub struct BautinCurvePoint {
    /// The equilibrium x.
    pub state: Vec<f64>,
    /// The three free parameters.
    pub params: [f64; 3],
    /// The frequency ω.
    pub omega: f64,
    /// The second Lyapunov coefficient (NaN if it could not be computed).
    pub l2: f64,
    /// ‖G‖∞ of the extended system (Hopf system and l1 = 0).
    pub residual: f64,
}

/// A computed curve of Bautin points in three parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct BautinCurve {
    /// The names of the three free parameters.
    pub parameters: [String; 3],
    /// The accepted points.
    pub points: Vec<BautinCurvePoint>,
    /// Located Bogdanov–Takens-like (ω → 0) and zero-Hopf points on the curve, by the index of the
    /// point before them and the label "BT" or "ZH".
    pub special: Vec<(usize, &'static str, BautinCurvePoint)>,
    /// What happened.
    pub log: ContinuationLog,
}

/// Continues a Bautin point (`x` at `params`, e.g. from [`continue_hopf_curve`]) in the three
/// parameters `names`: the Hopf extended system with the equation `l1(x, α) = 0` appended
/// (its row of the Jacobian by central differences). Every point carries l2 (D and E by differences
/// of the model's third derivative). `settings.ds` sets the direction in the first parameter.
pub fn continue_bautin_curve<M: VectorField + ?Sized>(
    model: &M,
    x: &[f64],
    params: &[f64],
    names: [&str; 3],
    settings: &ContinuationSettings,
) -> Result<BautinCurve, ContinuationError> {
    continue_bautin_curve_observed(model, x, params, names, settings, &mut keep_going)
}

/// [`continue_bautin_curve`] with an observer called after every accepted step.
pub fn continue_bautin_curve_observed<M: VectorField + ?Sized>(
    model: &M,
    x: &[f64],
    params: &[f64],
    names: [&str; 3],
    settings: &ContinuationSettings,
    observer: &mut dyn ContinuationObserver,
) -> Result<BautinCurve, ContinuationError> {
    let (pr, u0) = HopfCurveProblem::with_parameters(model, x, params, &names, true)?;
    let start = crate::core::palc::initial_point(&pr, &u0, settings)?;
    let curve = continue_curve_observed(&pr, start, settings, observer)?;
    let n = model.dim();
    let point = |c: &CurvePoint| {
        let p = pr.params_at(&c.u);
        let l2 = second_lyapunov(model, &FiniteDifferenceHigher(model), &c.u[..n], &p)
            .map_or(f64::NAN, |s| s.l2);
        BautinCurvePoint {
            state: c.u[..n].to_vec(),
            params: [c.u[3 * n + 1], c.u[3 * n + 2], c.u[3 * n + 3]],
            omega: c.u[3 * n],
            l2,
            residual: c.residual,
        }
    };
    let points = curve.points.iter().map(point).collect();
    let special = curve
        .zeros
        .iter()
        .map(|z| (z.after, z.name, point(&z.point)))
        .collect();
    Ok(BautinCurve {
        parameters: [
            names[0].to_string(),
            names[1].to_string(),
            names[2].to_string(),
        ],
        points,
        special,
        log: curve.log,
    })
}
