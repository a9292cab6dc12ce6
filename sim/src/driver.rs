//! The one simulation driver: a [`Stepper`] advances the closed loop one communication step at
//! a time and shows a [`Snapshot`]; [`Observer`]s (the trace, the interval summaries,
//! progress, the stability analysis' trajectories) attach to [`drive`], which steps and lets
//! each observer look at the steps it wants — the stepping algorithm separated from what is
//! recorded, as libcosim separates them.
//!
//! Steppers: the native loop ([`Loop`](crate::Loop), with the core law or any other
//! [`Law`](crate::Law), e.g. the stability analysis' extended law) and the co-simulation of the
//! packaged FMUs (in the `cascade-fmu` crate, `cli/`, next to the FMUs' wiring).

/// What every DG and the network show at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// The step's nominal time `k·dt`, s.
    pub t_s: f64,
    pub out: Vec<controller::Output<f64>>,
    /// Per DG active and reactive power at its terminals (EMT: from a SOGI meter), W, var.
    pub p_w: Vec<f64>,
    pub q_var: Vec<f64>,
    /// String current RMS (EMT: from the meter), A.
    pub i_rms_a: f64,
    /// Load power, W and var (EMT: from the meter at the PCC).
    pub p_load_w: f64,
    pub q_load_var: f64,
    /// Instantaneous string current and PCC voltage (EMT) or RMS PCC voltage (phasor).
    pub i_inst_a: f64,
    pub v_pcc_v: f64,
    /// RMS PCC voltage (EMT: from the meter at the PCC), V.
    pub v_pcc_rms_v: f64,
}

impl Snapshot {
    /// An all-zero snapshot of `n` DGs at `t = 0` (no outputs yet).
    pub fn zeros(n: usize) -> Snapshot {
        Snapshot {
            t_s: 0.0,
            out: Vec::with_capacity(n),
            p_w: vec![0.0; n],
            q_var: vec![0.0; n],
            i_rms_a: 0.0,
            p_load_w: 0.0,
            q_load_var: 0.0,
            i_inst_a: 0.0,
            v_pcc_v: 0.0,
            v_pcc_rms_v: 0.0,
        }
    }
}

/// A closed loop, initialised, advanced one communication step at a time.
pub trait Stepper {
    /// One communication step `t → t + dt`.
    fn advance(&mut self) -> Result<(), String>;

    /// What every DG and the network show now (after initialisation, or after the last step).
    /// A stepper that must fetch it (the co-simulation reads the FMUs) does so at most once
    /// per step, when an observer first asks.
    fn snapshot(&mut self) -> Result<&Snapshot, String>;

    /// Ends the run (the co-simulation terminates its FMUs); [`drive`] calls it once after
    /// the last step.
    fn finish(&mut self) -> Result<(), String> {
        Ok(())
    }
}

/// Something that looks at a run: at the initial state (`k = 0`) and after step `k` of
/// [`drive`], if it [wants](Observer::wants) that step.
pub trait Observer<S: ?Sized> {
    /// Whether to observe the state after step `k` (`0`: the initial state).
    fn wants(&self, k: u64) -> bool;

    /// Observes the state after step `k` (only called when [`wants`](Observer::wants)`(k)`).
    fn observe(&mut self, k: u64, stepper: &mut S) -> Result<(), String>;
}

/// Runs `steps` steps of `stepper`, showing the initial state and each step to the observers
/// (in the order given) that want it, then [finishes](Stepper::finish) the stepper.
pub fn drive<S: Stepper + ?Sized>(
    stepper: &mut S,
    steps: u64,
    observers: &mut [&mut dyn Observer<S>],
) -> Result<(), String> {
    let show = |k: u64, stepper: &mut S, observers: &mut [&mut dyn Observer<S>]| {
        for o in observers.iter_mut() {
            if o.wants(k) {
                o.observe(k, stepper)?;
            }
        }
        Ok::<(), String>(())
    };
    show(0, stepper, observers)?;
    for k in 1..=steps {
        stepper.advance()?;
        show(k, stepper, observers)?;
    }
    stepper.finish()
}

/// Progress: `f(k / steps)` after every hundredth of the run.
pub struct Progress<'f> {
    steps: u64,
    every: u64,
    f: &'f mut dyn FnMut(f64),
}

impl<'f> Progress<'f> {
    pub fn new(steps: u64, f: &'f mut dyn FnMut(f64)) -> Progress<'f> {
        Progress {
            steps,
            every: (steps / 100).max(1),
            f,
        }
    }
}

impl<S: ?Sized> Observer<S> for Progress<'_> {
    fn wants(&self, k: u64) -> bool {
        k > 0 && k.is_multiple_of(self.every)
    }

    fn observe(&mut self, k: u64, _: &mut S) -> Result<(), String> {
        (self.f)(k as f64 / self.steps as f64);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stepper whose snapshot counts its steps (and how often it was fetched).
    struct Counter {
        snap: Snapshot,
        fetched: u64,
        finished: bool,
    }

    impl Stepper for Counter {
        fn advance(&mut self) -> Result<(), String> {
            self.snap.t_s += 1.0;
            Ok(())
        }
        fn snapshot(&mut self) -> Result<&Snapshot, String> {
            self.fetched += 1;
            Ok(&self.snap)
        }
        fn finish(&mut self) -> Result<(), String> {
            self.finished = true;
            Ok(())
        }
    }

    struct Every(u64, Vec<(u64, f64)>);

    impl Observer<Counter> for Every {
        fn wants(&self, k: u64) -> bool {
            k.is_multiple_of(self.0)
        }
        fn observe(&mut self, k: u64, s: &mut Counter) -> Result<(), String> {
            let t = s.snapshot()?.t_s;
            self.1.push((k, t));
            Ok(())
        }
    }

    #[test]
    fn observers_see_the_steps_they_want_and_the_stepper_finishes() {
        let mut c = Counter {
            snap: Snapshot::zeros(1),
            fetched: 0,
            finished: false,
        };
        let (mut a, mut b) = (Every(2, Vec::new()), Every(3, Vec::new()));
        let mut fractions = Vec::new();
        let mut f = |x| fractions.push(x);
        let mut p = Progress::new(6, &mut f);
        drive(&mut c, 6, &mut [&mut a, &mut b, &mut p]).unwrap();
        assert_eq!(a.1, [(0, 0.0), (2, 2.0), (4, 4.0), (6, 6.0)]);
        assert_eq!(b.1, [(0, 0.0), (3, 3.0), (6, 6.0)]);
        assert_eq!(c.fetched, 7);
        assert!(c.finished);
        assert_eq!(fractions.len(), 6);
        assert_eq!(fractions[5], 1.0);
    }
}
