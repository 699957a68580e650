//! Initial-value problems as the solvers take them: the system with its parameters, where it
//! starts (a state, or a history for delayed systems), the initial mode of a hybrid system and
//! the time span.

/// An initial-value problem `x' = f(x, p)`, `x(t0) = x0` on `span = (t0, t_end)`, for a
/// smooth or hybrid system.
pub struct Ivp<'a, F: ?Sized> {
    /// The system.
    pub system: &'a F,
    /// Its parameter vector.
    pub params: &'a [f64],
    /// The initial state.
    pub x0: &'a [f64],
    /// The initial mode of a hybrid system (`None`: the system's own
    /// [`prv_model::Hybrid::initial_mode`]).
    pub mode0: Option<usize>,
    /// The time span `(t0, t_end)`.
    pub span: (f64, f64),
}

impl<'a, F: ?Sized> Ivp<'a, F> {
    /// The problem started in the system's own initial mode.
    pub fn new(system: &'a F, params: &'a [f64], x0: &'a [f64], span: (f64, f64)) -> Self {
        Ivp {
            system,
            params,
            x0,
            mode0: None,
            span,
        }
    }

    /// The same problem started in `mode0` (`None`: the system's own choice).
    pub fn with_mode(self, mode0: Option<usize>) -> Self {
        Ivp { mode0, ..self }
    }
}

/// The initial history `history(t, out)` of a delayed problem for `t ≤ t0`.
pub type History<'a> = &'a dyn Fn(f64, &mut [f64]);

/// A delayed initial-value problem: the initial state is replaced by the initial history
/// (`history(t0)` is the initial state).
pub struct DelayIvp<'a, F: ?Sized> {
    /// The system.
    pub system: &'a F,
    /// Its parameter vector.
    pub params: &'a [f64],
    /// The initial history for `t ≤ t0`.
    pub history: History<'a>,
    /// The initial mode of a hybrid system (`None`: the system's own
    /// [`prv_model::Hybrid::initial_mode`]).
    pub mode0: Option<usize>,
    /// The time span `(t0, t_end)`.
    pub span: (f64, f64),
}

impl<'a, F: ?Sized> DelayIvp<'a, F> {
    /// The problem started in the system's own initial mode.
    pub fn new(system: &'a F, params: &'a [f64], history: History<'a>, span: (f64, f64)) -> Self {
        DelayIvp {
            system,
            params,
            history,
            mode0: None,
            span,
        }
    }

    /// The same problem started in `mode0` (`None`: the system's own choice).
    pub fn with_mode(self, mode0: Option<usize>) -> Self {
        DelayIvp { mode0, ..self }
    }
}

/// The split of a delay-algebraic state `w = (x, z)`: `differential` components x, then
/// `algebraic` components z.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DdaeDims {
    /// Number of differential components.
    pub differential: usize,
    /// Number of algebraic components.
    pub algebraic: usize,
}
