//! The stored interpolant of the auxiliary (algebraic) components of an accepted step: z
//! re-solved at the five nodes from the step's continuous extension of x, and its time
//! derivative at both ends by the problem's [`Problem::aux_slope`] (the implicit function
//! theorem), so the stored z is C¹ across step ends (the Hermite–Birkhoff interpolant of
//! `crate::aux_interpolant`).
//!
//! A step's end slope is the next step's start slope when nothing happens in between (no
//! breaking point, no event: the same state and the same delayed arguments), so it is carried
//! over instead of recomputed; after a breaking point or a reset the start slope is computed
//! from the right limits, so the true kinks stay kinks.

use super::{Accepted, Problem, Stepper};
use crate::aux_interpolant::{set_end_slopes, AUX_NODES};
use crate::dense::eval_terms;
use crate::error::IntegrateError;

impl<P: Problem> Stepper<'_, P> {
    /// The auxiliary components at the interpolation nodes of the accepted step (re-solved
    /// from the dense state), its full end state and the end-slope coefficients.
    pub(super) fn extend_aux(&mut self, a: &Accepted) -> Result<(), IntegrateError> {
        let (n, na, m, t, hh) = (self.n, self.na, self.m, self.t, a.h);
        let s = &mut self.scratch;
        s.aux_nodes[..na].copy_from_slice(&self.w[n..]);
        for j in 1..AUX_NODES {
            let tj = t + hh * (j as f64) / ((AUX_NODES - 1) as f64);
            eval_terms(&s.seg, n, m, (tj - t) / hh, &mut s.wj[..n]);
            s.wj[n..].copy_from_slice(&self.w[n..]);
            self.history.fill(tj, t, &mut s.xd);
            self.problem.aux(self.mode, tj, &mut s.wj, &s.xd)?;
            self.stats.algebraic_solves += 1;
            s.aux_nodes[j * na..(j + 1) * na].copy_from_slice(&s.wj[n..]);
        }
        s.w_new[n..].copy_from_slice(&s.aux_nodes[(AUX_NODES - 1) * na..AUX_NODES * na]);
        if !self.slope_carried {
            self.history.fill(t, t, &mut s.xd);
            self.history.fill_slope(t, t, &mut s.xd_slope);
            self.problem.aux_slope(
                self.mode,
                t,
                &self.w,
                &s.xd,
                &s.xd_slope,
                &mut s.z_slope_start,
            )?;
        }
        self.slope_carried = false;
        let t1 = a.t_next;
        self.history.fill(t1, t, &mut s.xd);
        self.history.fill_slope(t1, t, &mut s.xd_slope);
        self.problem.aux_slope(
            self.mode,
            t1,
            &s.w_new,
            &s.xd,
            &s.xd_slope,
            &mut s.z_slope_end,
        )?;
        set_end_slopes(&mut s.aux_nodes, na, hh, &s.z_slope_start, &s.z_slope_end);
        Ok(())
    }

    /// After a step that ends without a breaking point or an event: its end slope is the next
    /// step's start slope.
    pub(super) fn carry_aux_slope(&mut self) {
        if self.na > 0 {
            let s = &mut self.scratch;
            s.z_slope_start.copy_from_slice(&s.z_slope_end);
            self.slope_carried = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{solve_hybrid_ddae, DdaeDims, DelayIvp, EventOptions, Method, NoObserver};
    use crate::{SolverOptions, Storage};
    use prv_model::VesselValvePipe;
    use std::cell::Cell;

    const TAU: f64 = 0.25;

    /// The closed valve with the vessel at the set pressure, a quiescent pipe.
    fn closed(_t: f64, out: &mut [f64]) {
        out.copy_from_slice(&[0.0, 0.0, 3.0, 0.0]);
    }

    /// The jumps of the stored f′ at the step ends of the pipe DDAE's emergency opening with
    /// impacts (q = 1, β = 7, τ = 0.25): `(jump, |f′|, kink)` per step end, `kink` when the step
    /// end is an impact or its echo `t_e + kτ` (k ≤ 9 levels, as the stepper propagates them;
    /// the reset of y2 makes f′ jump there). The breaking points `kτ` of the start are no kinks
    /// here: the closed valve's history is consistent with Eq 37.
    fn slope_jumps(method: Method) -> Vec<(f64, f64, bool)> {
        let p = [0.39, 3.0, 7.0, 1.0, TAU, 48.2];
        let opts = SolverOptions {
            storage: Storage::Dense,
            ..SolverOptions::with(method, 1e-9, 1e-11)
        };
        let dims = DdaeDims {
            differential: 3,
            algebraic: 1,
        };
        let valve = VesselValvePipe::default();
        let ivp = DelayIvp::new(&valve, &p, &closed, (0.0, 40.0));
        let tr = solve_hybrid_ddae(&ivp, dims, &opts, &EventOptions::default(), &mut NoObserver)
            .unwrap();
        let impacts: Vec<f64> = tr.events.iter().map(|e| e.t).collect();
        assert!(impacts.len() >= 3, "{:?}", tr.events);
        let near = |b: f64, s: f64| (b - s).abs() <= 1e-9 * b.max(1.0);
        let kink = |b: f64| {
            impacts
                .iter()
                .any(|&te| (0..=9).any(|k| near(b, te + k as f64 * TAU)))
        };
        let store = tr.dense.unwrap();
        let guess = Cell::new(0);
        let (mut left, mut right) = ([0.0; 4], [0.0; 4]);
        let ends: Vec<f64> = store.steps().map(|(_, t_end, _)| t_end).collect();
        ends[..ends.len() - 1]
            .iter()
            .map(|&b| {
                store.slope_side_near(b, false, &guess, false, &mut left);
                store.slope_side_near(b, true, &guess, false, &mut right);
                ((left[3] - right[3]).abs(), left[3].abs(), kink(b))
            })
            .collect()
    }

    #[test]
    fn the_stored_algebraic_state_is_c1_at_step_ends_and_keeps_its_kinks() {
        for method in [Method::Dop853, Method::Dopri5] {
            let jumps = slope_jumps(method);
            let smooth: Vec<_> = jumps.iter().filter(|j| !j.2).collect();
            let kinks: Vec<_> = jumps.iter().filter(|j| j.2).collect();
            assert!(smooth.len() > 100 && kinks.len() > 10, "{method:?}");
            // at an ordinary step end both sides are the same slope, up to rounding of the
            // interpolant's coefficients
            for (jump, slope, _) in &smooth {
                assert!(
                    *jump <= 1e-9 * (1.0 + slope),
                    "{method:?}: {jump} at |f′| = {slope}"
                );
            }
            // the impacts and their echoes are true kinks of f, hit as step ends: they stay
            // jumps (the smallest is ≈ 1e-3 of |f′|)
            for (jump, slope, _) in &kinks {
                assert!(
                    *jump > 1e-4 * (1.0 + slope),
                    "{method:?}: {jump} at |f′| = {slope}"
                );
            }
        }
    }

    /// With [`SolverOptions::reset_break_levels`] = 40 every echo `t_e + kτ`, k ≤ 40, of an
    /// impact of the pipe DDAE (q = 1, β = 7, τ = 0.25) is a step end, and for 10 ≤ k ≤ 20
    /// the stored f′ still jumps there by more than 1e-6 (1 + |f′|), a thousand times the
    /// C¹ rounding of ordinary step ends (the renewal equation, Eq 37, does not smooth the
    /// kink; it decays slowly, to ≈ 1e-8 by k ≈ 40 here); with the default depth (order
    /// + 1 = 9 levels) the echoes beyond 9 levels are no step ends.
    #[test]
    fn deeper_breaking_points_of_resets_hit_the_echoes_of_the_impacts() {
        let p = [0.39, 3.0, 7.0, 1.0, TAU, 48.2];
        let dims = DdaeDims {
            differential: 3,
            algebraic: 1,
        };
        let valve = VesselValvePipe::default();
        let span = (0.0, 40.0);
        let ivp = DelayIvp::new(&valve, &p, &closed, span);
        let solve = |levels: Option<usize>| {
            let opts = SolverOptions {
                storage: Storage::Dense,
                reset_break_levels: levels,
                ..SolverOptions::with(Method::Dop853, 1e-9, 1e-11)
            };
            solve_hybrid_ddae(&ivp, dims, &opts, &EventOptions::default(), &mut NoObserver).unwrap()
        };
        let near = |b: f64, s: f64| (b - s).abs() <= 1e-9 * b.max(1.0);
        let echoes = |impacts: &[f64], ks: std::ops::RangeInclusive<usize>| -> Vec<f64> {
            impacts
                .iter()
                .flat_map(|&te| ks.clone().map(move |k| te + k as f64 * TAU))
                .filter(|&b| b < span.1 - 1e-6)
                .collect()
        };
        let deep = solve(Some(40));
        let impacts: Vec<f64> = deep.events.iter().map(|e| e.t).collect();
        assert!(impacts.len() >= 3, "{:?}", deep.events);
        let store = deep.dense.as_ref().unwrap();
        let ends: Vec<f64> = store.steps().map(|(_, t_end, _)| t_end).collect();
        let is_end = |ends: &[f64], b: f64| ends.iter().any(|&e| near(e, b));
        let far = echoes(&impacts, 10..=40);
        assert!(far.len() > 30, "{}", far.len());
        let guess = Cell::new(0);
        let (mut left, mut right) = ([0.0; 4], [0.0; 4]);
        for &b in &far {
            assert!(is_end(&ends, b), "echo {b} is no step end");
        }
        for b in echoes(&impacts, 10..=20) {
            let e = *ends.iter().find(|&&e| near(e, b)).unwrap();
            store.slope_side_near(e, false, &guess, false, &mut left);
            store.slope_side_near(e, true, &guess, false, &mut right);
            let (jump, slope) = ((left[3] - right[3]).abs(), left[3].abs());
            assert!(
                jump > 1e-6 * (1.0 + slope),
                "echo {b}: {jump} at |f′| = {slope}"
            );
        }
        let shallow = solve(None);
        let impacts: Vec<f64> = shallow.events.iter().map(|e| e.t).collect();
        let ends: Vec<f64> = shallow
            .dense
            .as_ref()
            .unwrap()
            .steps()
            .map(|(_, t_end, _)| t_end)
            .collect();
        let far = echoes(&impacts, 10..=40);
        let hit = far.iter().filter(|&&b| is_end(&ends, b)).count();
        assert!(hit * 10 < far.len(), "{hit} of {}", far.len());
        assert!(echoes(&impacts, 0..=9).iter().all(|&b| is_end(&ends, b)));
    }
}
