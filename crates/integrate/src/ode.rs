//! ODE and hybrid-ODE solvers: [`solve_ode`], [`solve_ode_with_events`], [`solve_hybrid`].

use crate::error::IntegrateError;
use crate::events::{EventAction, EventOptions};
use crate::ivp::Ivp;
use crate::options::SolverOptions;
use crate::stepper::{NoObserver, Observer, Problem, StartSpec, Stepper};
use crate::Trajectory;
use prv_model::{EventSpec, HybridVectorField, VectorField};

/// A [`VectorField`] with its parameters as a stepper [`Problem`].
pub struct OdeProblem<'a, F: ?Sized> {
    f: &'a F,
    p: &'a [f64],
}

impl<F: VectorField + ?Sized> Problem for OdeProblem<'_, F> {
    fn dim(&self) -> usize {
        self.f.dim()
    }
    #[inline(always)]
    fn rhs(
        &self,
        _mode: usize,
        _t: f64,
        x: &[f64],
        _xd: &[f64],
        dx: &mut [f64],
    ) -> Result<(), IntegrateError> {
        self.f.rhs(x, self.p, dx);
        Ok(())
    }
}

fn check_params(names: usize, p: &[f64]) -> Result<(), IntegrateError> {
    if names != p.len() {
        return Err(IntegrateError::InvalidInput {
            name: "p",
            value: p.len() as f64,
            requirement: "parameter vector must have the model's length",
        });
    }
    Ok(())
}

/// Integrates the autonomous ODE `x' = f(x, p)` from `x0` over `span = (t0, t1)` with an
/// explicit adaptive pair (see [`crate::Method`]).
pub fn solve_ode<F: VectorField + ?Sized>(
    f: &F,
    p: &[f64],
    x0: &[f64],
    span: (f64, f64),
    opts: &SolverOptions,
) -> Result<Trajectory, IntegrateError> {
    solve_ode_observed(f, p, x0, span, opts, &mut NoObserver)
}

/// [`solve_ode`] with an [`Observer`] called after every accepted step (streaming).
pub fn solve_ode_observed<F: VectorField + ?Sized, O: Observer>(
    f: &F,
    p: &[f64],
    x0: &[f64],
    span: (f64, f64),
    opts: &SolverOptions,
    obs: &mut O,
) -> Result<Trajectory, IntegrateError> {
    let ev = EventOptions::default();
    Stepper::ode_with(&Ivp::new(f, p, x0, span), opts, &ev)?.run(obs)
}

impl<'a, F: VectorField + ?Sized> Stepper<'a, OdeProblem<'a, F>> {
    /// A stepper for the ODE `ivp` (for manual stepping; [`solve_ode`] runs it to the end).
    pub fn ode(ivp: &Ivp<'a, F>, opts: &SolverOptions) -> Result<Self, IntegrateError> {
        Self::ode_with(ivp, opts, &EventOptions::default())
    }

    fn ode_with(
        ivp: &Ivp<'a, F>,
        opts: &SolverOptions,
        ev: &EventOptions,
    ) -> Result<Self, IntegrateError> {
        let (f, p) = (ivp.system, ivp.params);
        check_params(f.parameter_names().len(), p)?;
        Stepper::new(
            OdeProblem { f, p },
            StartSpec {
                span: ivp.span,
                x0: ivp.x0,
                mode0: 0,
                delays: Vec::new(),
                history: None,
                opts,
                ev,
            },
        )
    }
}

/// A user event on a plain ODE: `g(t, x) = 0` crossed in `spec.direction`.
pub struct UserEvent<'a> {
    /// Name and direction.
    pub spec: EventSpec,
    /// [`EventAction::Stop`] or [`EventAction::Record`] (`Reset` acts as `Record`).
    pub action: EventAction,
    /// The event function.
    pub g: &'a (dyn Fn(f64, &[f64]) -> f64 + Send + Sync),
}

impl std::fmt::Debug for UserEvent<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("UserEvent")
            .field("spec", &self.spec)
            .field("action", &self.action)
            .finish()
    }
}

struct OdeEvents<'a, F: ?Sized> {
    f: &'a F,
    p: &'a [f64],
    specs: Vec<EventSpec>,
    events: &'a [UserEvent<'a>],
}

impl<F: VectorField + ?Sized> Problem for OdeEvents<'_, F> {
    fn dim(&self) -> usize {
        self.f.dim()
    }
    #[inline(always)]
    fn rhs(
        &self,
        _mode: usize,
        _t: f64,
        x: &[f64],
        _xd: &[f64],
        dx: &mut [f64],
    ) -> Result<(), IntegrateError> {
        self.f.rhs(x, self.p, dx);
        Ok(())
    }
    fn events(&self, _mode: usize) -> &[EventSpec] {
        &self.specs
    }
    fn event_value(&self, _mode: usize, k: usize, t: f64, w: &[f64], _xd: &[f64]) -> f64 {
        (self.events[k].g)(t, w)
    }
    fn default_action(&self, _mode: usize, k: usize) -> EventAction {
        match self.events[k].action {
            EventAction::Reset => EventAction::Record,
            a => a,
        }
    }
}

/// [`solve_ode`] with user event functions located on the dense output (see
/// [`crate::events`]) that stop the solve or are recorded.
pub fn solve_ode_with_events<F: VectorField + ?Sized, O: Observer>(
    ivp: &Ivp<'_, F>,
    opts: &SolverOptions,
    events: &[UserEvent<'_>],
    ev: &EventOptions,
    obs: &mut O,
) -> Result<Trajectory, IntegrateError> {
    let (f, p) = (ivp.system, ivp.params);
    check_params(f.parameter_names().len(), p)?;
    let prob = OdeEvents {
        f,
        p,
        specs: events.iter().map(|e| e.spec).collect(),
        events,
    };
    let start = StartSpec {
        span: ivp.span,
        x0: ivp.x0,
        mode0: 0,
        delays: Vec::new(),
        history: None,
        opts,
        ev,
    };
    Stepper::new(prob, start)?.run(obs)
}

/// A [`HybridVectorField`] with its parameters as a stepper [`Problem`].
pub struct HybridProblem<'a, F: ?Sized> {
    f: &'a F,
    p: &'a [f64],
}

impl<F: HybridVectorField + ?Sized> Problem for HybridProblem<'_, F> {
    fn dim(&self) -> usize {
        HybridVectorField::dim(self.f)
    }
    #[inline(always)]
    fn rhs(
        &self,
        mode: usize,
        _t: f64,
        x: &[f64],
        _xd: &[f64],
        dx: &mut [f64],
    ) -> Result<(), IntegrateError> {
        self.f.mode_rhs(mode, x, self.p, dx);
        Ok(())
    }
    fn n_modes(&self) -> usize {
        self.f.modes().len()
    }
    fn events(&self, mode: usize) -> &[EventSpec] {
        self.f.events(mode)
    }
    #[inline]
    fn event_value(&self, mode: usize, k: usize, _t: f64, w: &[f64], xd: &[f64]) -> f64 {
        self.f.event_value(mode, k, w, xd, self.p)
    }
    #[inline]
    fn event_component(&self, mode: usize, k: usize) -> Option<(usize, f64)> {
        self.f.event_component(mode, k, self.p)
    }
    fn reset(&self, mode: usize, k: usize, _t: f64, w: &mut [f64], xd: &[f64]) -> usize {
        self.f.reset(mode, k, w, xd, self.p)
    }
    fn accumulation(
        &self,
        mode: usize,
        k: usize,
        _t: f64,
        w: &mut [f64],
        xd: &[f64],
    ) -> Option<usize> {
        self.f.accumulation(mode, k, w, xd, self.p)
    }
}

/// Integrates a hybrid ODE ([`HybridVectorField`]): the mode's vector field between events,
/// events located on the dense output (dip test included), the reset map at each firing, and
/// the accumulation rule ([`crate::ZenoRule`]) for Zeno sequences. The initial mode is
/// [`prv_model::Hybrid::initial_mode`] unless `ivp.mode0` is given.
pub fn solve_hybrid<F: HybridVectorField + ?Sized, O: Observer>(
    ivp: &Ivp<'_, F>,
    opts: &SolverOptions,
    ev: &EventOptions,
    obs: &mut O,
) -> Result<Trajectory, IntegrateError> {
    Stepper::hybrid(ivp, opts, ev)?.run(obs)
}

impl<'a, F: HybridVectorField + ?Sized> Stepper<'a, HybridProblem<'a, F>> {
    /// A stepper for the hybrid ODE `ivp` (for manual stepping; [`solve_hybrid`] runs it to
    /// the end).
    pub fn hybrid(
        ivp: &Ivp<'a, F>,
        opts: &SolverOptions,
        ev: &EventOptions,
    ) -> Result<Self, IntegrateError> {
        let (f, p, x0) = (ivp.system, ivp.params, ivp.x0);
        check_params(f.parameter_names().len(), p)?;
        let mode = ivp.mode0.unwrap_or_else(|| f.initial_mode(x0, &[], p));
        if mode >= f.modes().len() {
            return Err(IntegrateError::InvalidInput {
                name: "mode0",
                value: mode as f64,
                requirement: "must be a mode index of the system",
            });
        }
        Stepper::new(
            HybridProblem { f, p },
            StartSpec {
                span: ivp.span,
                x0,
                mode0: mode,
                delays: Vec::new(),
                history: None,
                opts,
                ev,
            },
        )
    }
}
