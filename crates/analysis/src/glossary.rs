//! The dimensionless quantities of the models in physical terms, one line each (Eqs 1, 2, 9,
//! 10, 14, 38): what `prv convert` and the verdict print beside the values.

use prv_model::Dimensionless;
use serde::Serialize;

/// One dimensionless quantity: its symbol, name, meaning and value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Definition {
    /// The symbol (`zeta`, `delta`, …, as in the JSON keys).
    pub key: &'static str,
    /// The symbol as printed (ζ, δ, …).
    pub symbol: &'static str,
    /// Its name.
    pub name: &'static str,
    /// What it means physically, with its formula.
    pub meaning: &'static str,
    /// Its value for the valve.
    pub value: f64,
}

/// The definitions of ζ, δ, β, q and, with a pipe, τ and φ, with the values of `d`.
pub fn definitions(d: &Dimensionless) -> Vec<Definition> {
    let mut out = vec![
        Definition {
            key: "zeta",
            symbol: "ζ",
            name: "damping ratio",
            meaning: "how strongly the valve's motion is damped, ζ = c / (2 m ω_n) (Eq 1); \
                      1 is critical damping",
            value: d.zeta,
        },
        Definition {
            key: "delta",
            symbol: "δ",
            name: "set pressure",
            meaning: "the gauge set pressure over the ambient pressure, δ = p_set / p0 \
                      (the spring's precompression z0 over z_ref = A p0 / k, Eq 2)",
            value: d.delta,
        },
        Definition {
            key: "beta",
            symbol: "β",
            name: "system stiffness",
            meaning: "how stiff the fluid in the vessel is, β = K Q_ref / (V ω_n p0) (Eq 14); \
                      a large vessel has a small β",
            value: d.beta,
        },
        Definition {
            key: "q",
            symbol: "q",
            name: "flow rate",
            meaning: "the inlet flow in units of the flow through the valve at the reference \
                      lift and pressure, q = Q_in / Q_ref (Eq 10)",
            value: d.q,
        },
    ];
    if let (Some(tau), Some(phi)) = (d.tau, d.phi) {
        out.push(Definition {
            key: "tau",
            symbol: "τ",
            name: "pipe delay",
            meaning: "the time a pressure wave needs down the pipe and back, τ = 2 l ω_n / a, \
                      in units of 1/ω_n",
            value: tau,
        });
        out.push(Definition {
            key: "phi",
            symbol: "φ",
            name: "pipe parameter",
            meaning: "the pipe's wave impedance against the valve's flow, \
                      φ = ρ a Q_ref / (A_p p0) (Eq 38); a narrow pipe has a large φ",
            value: phi,
        });
    }
    out
}
