//! The step loop: one accepted step (refine, detect, respond, integrate, the energy check and
//! its rollbacks), the detection that each try makes, and the tallies of an accepted step.

use super::*;

impl World {
    /// One accepted step (of `dt_now`, or less if the adaptive rule halves it).
    pub fn step(&mut self) -> Result<f64, Diverged> {
        self.step_at_most(f64::INFINITY)
    }

    /// One accepted step no longer than `max_dt` (to land on an output time).
    pub fn step_at_most(&mut self, max_dt: f64) -> Result<f64, Diverged> {
        if self.options.lod {
            self.timed(Stage::Refine, |w| w.refine());
        }
        self.follow_references();
        self.timed(Stage::Rollback, |w| w.save());
        loop {
            // A `max_dt` that falls short of the step by rounding only (time landing on an
            // output time after sums of steps, or on an input's log time rounded to the ns)
            // takes the whole step: the steps then do not depend on where the caller lands, so
            // a replay repeats a run bit for bit.
            let dt = if max_dt >= self.dt_now - (1e-6 * self.dt_now).max(1e-9) {
                self.dt_now
            } else {
                max_dt
            };
            self.timed(Stage::Integrate, |w| w.integrate(dt));
            self.t = self.saved_t + dt;
            self.timed(Stage::Kinematics, |w| w.move_obstacles());
            self.detect(dt);
            let bad = self.bodies.iter().position(|b| {
                !b.now
                    .state
                    .q
                    .iter()
                    .chain(b.now.state.v.iter())
                    .chain(&b.now.state.flesh.length)
                    .all(|x| x.is_finite())
            });
            let check = if bad.is_none() && self.options.adaptive {
                self.timed(Stage::Rollback, |w| w.energy_excess(dt))
            } else {
                Excess::NONE
            };
            let excess = check.excess;
            // A step that carried some element near something farther than half its flesh is
            // taken again at half size whatever the energy says: the contact test looks at where
            // the step ends, and a surface carried through a thin obstacle (or all the way
            // through the ground) leaves no contact to see.
            if bad.is_none()
                && self.options.adaptive
                && dt > self.options.dt_min * (1.0 + 1e-9)
                && self.timed(Stage::Rollback, |w| w.may_tunnel())
            {
                log::debug!("t={:.6} dt={dt:.3e} may tunnel: halved", self.t);
                self.timed(Stage::Rollback, |w| w.restore());
                self.stats.rollbacks += 1;
                self.dt_now = (dt * 0.5).max(self.options.dt_min);
                self.hold = HOLD_AFTER_ROLLBACK;
                continue;
            }
            let grew = excess > 0.0;
            // Halving cures what the step size causes; a growth left at the smallest step is
            // accepted (counted as forced). The first version also accepted a growth that one
            // halving did not cut by 30 % as a jump no step removes: most such growths were
            // events inside the step (a segment sliding over an envelope's rim) that fell
            // roughly like dt once the step no longer spanned them, and it forced 845 steps
            // of 8 497 in a quadruped's drop (8 of 7 218 without it).
            let can_halve = self.options.adaptive && dt > self.options.dt_min * (1.0 + 1e-9);
            if bad.is_none() && (!grew || !can_halve) {
                if grew {
                    log::debug!("t={:.6} dt={dt:.3e} forced (excess {excess:.3e})", self.t);
                    self.stats.forced += 1;
                }
                self.drift += check.growth;
                self.drift_min = self.drift_min.min(self.drift);
                self.accept(dt, check.ratio());
                return Ok(dt);
            }
            if let Some(bi) = bad {
                if !(self.options.adaptive && dt > self.options.dt_min * (1.0 + 1e-9)) {
                    return Err(Diverged {
                        body: self.bodies[bi].name.clone(),
                        step: self.stats.steps + 1,
                        t: self.t,
                        dt_min: self.options.dt_min,
                    });
                }
            }
            self.timed(Stage::Rollback, |w| w.restore());
            self.stats.rollbacks += 1;
            self.dt_now = (dt * 0.5).max(self.options.dt_min);
            self.hold = HOLD_AFTER_ROLLBACK;
        }
    }

    /// A step of `dt` kept, its energy growth `ratio` times what was allowed: the next may
    /// double if this one left room for it (and no rollback came just before).
    fn accept(&mut self, dt: f64, ratio: f64) {
        self.count_contacts();
        let s = &mut self.stats;
        s.steps += 1;
        s.dt_min = s.dt_min.min(dt);
        s.dt_max = s.dt_max.max(dt);
        if self.hold > 0 {
            self.hold -= 1;
        } else if ratio < GROW_BELOW && self.dt_now < self.options.dt {
            let grow = if ratio < GROW_FOUR_BELOW { 4.0 } else { 2.0 };
            self.dt_now = (self.dt_now * grow).min(self.options.dt);
        }
    }

    /// Stages 1–4 and the response at the current state: kinematics, the free update over the
    /// step just taken (`dt`; 0 for the initial state), contacts, kernel impulses, contact
    /// forces and energies.
    pub fn detect(&mut self, dt: f64) {
        self.timed(Stage::Kinematics, |w| w.kinematics());
        self.timed(Stage::FreeUpdate, |w| w.free_update(dt));
        self.timed(Stage::BroadPhase, |w| w.broad_phase());
        self.timed(Stage::FleshVsObstacles, |w| w.flesh_vs_obstacles());
        self.timed(Stage::FleshVsFlesh, |w| {
            w.flesh_vs_flesh();
            w.wake_touched();
        });
        self.timed(Stage::KernelImpulses, |w| {
            w.kernel_impulses();
            // Poses are final here (the impulses change only velocities).
            w.refresh_free_links();
            w.onset_impulses(dt);
        });
        self.timed(Stage::Respond, |w| w.respond());
    }

    /// The contact counts and depth of the step just accepted, into the run's maxima (a try
    /// that was rolled back is not the run: counted at every detection, the grasp scene
    /// reported 24 mm where no accepted step went past 14, measured).
    fn count_contacts(&mut self) {
        let n = self.contacts.len() + self.flesh_contacts.len();
        self.stats.max_contacts = self.stats.max_contacts.max(n);
        self.stats.max_flesh_contacts =
            self.stats.max_flesh_contacts.max(self.flesh_contacts.len());
        for c in &self.contacts {
            self.stats.max_penetration = self.stats.max_penetration.max(c.depth);
        }
        for c in &self.flesh_contacts {
            self.stats.max_penetration = self.stats.max_penetration.max(c.depth);
        }
    }

    /// Step 1: poses and velocities of every link.
    pub fn kinematics(&mut self) {
        for b in &mut self.bodies {
            b.refresh_kinematics();
        }
    }
}
