//! Per-stage timers inside the pipeline (as MuJoCo's `mjTIMER_*`): thread CPU time spent in each
//! stage, summed over a run. Off unless asked ([`World::time_stages`]): then each stage costs
//! one branch.

use super::World;

/// The stages of a step, in pipeline order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Automatic resolution between steps.
    Refine,
    /// ABA, the integrator and joint-limit stops (step 5, second half).
    Integrate,
    /// Obstacles moved along their paths, link poses and velocities (step 1).
    Kinematics,
    /// The flesh's free motion (step 2).
    FreeUpdate,
    BroadPhase,
    /// Steps 3 and 4.
    FleshVsObstacles,
    FleshVsFlesh,
    KernelImpulses,
    /// Contact wrenches, joint torques, energies (step 5, first half).
    Respond,
    /// The adaptive rule: save, energy check, motion bound, restore.
    Rollback,
}

impl Stage {
    pub const ALL: [Stage; 10] = [
        Stage::Refine,
        Stage::Integrate,
        Stage::Kinematics,
        Stage::FreeUpdate,
        Stage::BroadPhase,
        Stage::FleshVsObstacles,
        Stage::FleshVsFlesh,
        Stage::KernelImpulses,
        Stage::Respond,
        Stage::Rollback,
    ];

    /// Its name in benchmark output (`<name>_ns`).
    pub fn name(self) -> &'static str {
        match self {
            Stage::Refine => "refine",
            Stage::Integrate => "integrate",
            Stage::Kinematics => "kinematics",
            Stage::FreeUpdate => "free_update",
            Stage::BroadPhase => "broad_phase",
            Stage::FleshVsObstacles => "flesh_vs_obstacles",
            Stage::FleshVsFlesh => "flesh_vs_flesh",
            Stage::KernelImpulses => "kernel_impulses",
            Stage::Respond => "respond",
            Stage::Rollback => "rollback",
        }
    }
}

/// Thread CPU ns spent per stage, and how many times each ran.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timers {
    pub ns: [u64; Stage::ALL.len()],
    pub calls: [u64; Stage::ALL.len()],
}

impl Timers {
    pub fn ns(&self, s: Stage) -> u64 {
        self.ns[s as usize]
    }
}

/// This thread's CPU time, ns.
pub fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we own.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

impl World {
    /// Turns the per-stage timers on (from zero) or off.
    pub fn time_stages(&mut self, on: bool) {
        self.timers = on.then(Timers::default);
    }

    /// The timers so far (`None` while off).
    pub fn timers(&self) -> Option<&Timers> {
        self.timers.as_ref()
    }

    /// Runs `f` as stage `s`, timed when the timers are on.
    #[inline]
    pub(super) fn timed<R>(&mut self, s: Stage, f: impl FnOnce(&mut World) -> R) -> R {
        if self.timers.is_none() {
            return f(self);
        }
        let t0 = thread_cpu_ns();
        let r = f(self);
        let d = thread_cpu_ns().saturating_sub(t0);
        if let Some(t) = self.timers.as_mut() {
            t.ns[s as usize] += d;
            t.calls[s as usize] += 1;
        }
        r
    }
}
