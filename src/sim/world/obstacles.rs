//! Rigid obstacles: their paths, adding and removing them between steps, the broad phase, and
//! stage 3 (flesh against obstacles).

use super::*;

/// An obstacle's path: `position(t) = p0 + velocity·(clamp(t, t0, until) − t0) +
/// amplitude·sin(2π f t)`. A scene's scripted obstacles start at t0 = 0 and never stop; an
/// obstacle driven by `/collision_object` MOVEs glides from its last pose at the velocity
/// estimated from the last two, for as long as they were apart, then holds.
#[derive(Clone, Copy, Debug)]
pub struct ObstaclePath {
    pub pose0: Pose,
    pub velocity: Vec3,
    pub amplitude: Vec3,
    pub frequency: f64,
    /// Coulomb friction, kinetic and static (≥ kinetic).
    pub friction: f64,
    pub static_friction: f64,
    pub t0: f64,
    pub until: f64,
}

impl ObstaclePath {
    /// Resting at `pose` for ever.
    pub fn fixed(pose: Pose, friction: f64) -> Self {
        ObstaclePath {
            pose0: pose,
            velocity: Vec3::zeros(),
            amplitude: Vec3::zeros(),
            frequency: 0.0,
            friction,
            static_friction: friction,
            t0: 0.0,
            until: f64::INFINITY,
        }
    }
    pub fn moves(&self) -> bool {
        self.velocity != Vec3::zeros() || (self.amplitude != Vec3::zeros() && self.frequency > 0.0)
    }
    pub fn pose(&self, t: f64) -> Pose {
        let w = 2.0 * std::f64::consts::PI * self.frequency;
        let glide = t.clamp(self.t0, self.until) - self.t0;
        Pose::new(
            self.pose0.rot,
            self.pose0.trans + self.velocity * glide + self.amplitude * (w * t).sin(),
        )
    }
    pub fn velocity(&self, t: f64) -> Vec3 {
        let w = 2.0 * std::f64::consts::PI * self.frequency;
        let v = if t >= self.t0 && t < self.until {
            self.velocity
        } else {
            Vec3::zeros()
        };
        v + self.amplitude * (w * (w * t).cos())
    }
}

/// A rigid obstacle of the world: what messages call it, its shape where it is now, and its
/// path.
pub struct ObstacleEntry {
    pub name: String,
    pub solid: Obstacle,
    pub path: ObstaclePath,
}

impl World {
    /// A new obstacle at rest at `pose` (between steps; then [`Self::obstacles_changed`]).
    pub fn add_obstacle(&mut self, name: &str, obstacle: Obstacle, pose: &Pose, friction: f64) {
        self.obstacles.push(ObstacleEntry {
            name: name.to_string(),
            solid: obstacle,
            path: ObstaclePath::fixed(*pose, friction),
        });
    }

    /// Removes the obstacles `remove` says (indices of the others shift down, in order).
    pub fn remove_obstacles(&mut self, remove: &[bool]) {
        let mut k = 0;
        self.obstacles.retain(|_| {
            k += 1;
            !remove[k - 1]
        });
        // The stick points name obstacles by index.
        for b in &mut self.bodies {
            b.now.stick_obstacle.fill(Default::default());
        }
    }

    /// After obstacles were added, removed or moved between steps: the broad phase's leaves
    /// again, and the contacts, forces and energies at the current state, so that the next
    /// step's energy check starts from what the change made (it is work done from outside).
    pub fn obstacles_changed(&mut self) {
        self.index_leaves();
        self.move_obstacles();
        self.detect(0.0);
    }

    pub fn move_obstacles(&mut self) {
        let t = self.t;
        for o in &mut self.obstacles {
            if o.path.moves() {
                o.solid.set_pose(&o.path.pose(t));
            }
        }
    }

    /// The world box of every element and bounded obstacle, and the pairs that overlap.
    pub fn broad_phase(&mut self) {
        for (k, &(bi, ei)) in self.leaves.iter().enumerate() {
            let b = &self.bodies[bi];
            if !b.active[ei] {
                // An unused resolution: an empty box, which meets nothing.
                self.boxes[k] = Aabb {
                    min: Vec3::repeat(f64::INFINITY),
                    max: Vec3::repeat(f64::NEG_INFINITY),
                };
                continue;
            }
            let w = link_pose(b, ei);
            let lb = &b.shape.local_box[ei];
            self.boxes[k] = lb.transformed(&w);
        }
        let n = self.leaves.len();
        for (j, &o) in self.bounded.iter().enumerate() {
            self.boxes[n + j] = self.obstacles[o].solid.aabb.expect("bounded obstacle");
        }
        self.broad.find_pairs(&self.boxes);
    }

    /// Step 3: springs that enter an obstacle put their sample point at the entry point (the
    /// obstacle is rigid), then the deformation propagates through the element's zone. The
    /// spring segment is tested at its rest length.
    pub fn flesh_vs_obstacles(&mut self) {
        self.contacts.clear();
        self.obstacle_power = 0.0;
        let n = self.leaves.len();
        // Bounded obstacles from the broad phase, then half-spaces against every element.
        for k in 0..self.broad.pairs.len() {
            let (a, b) = self.broad.pairs[k];
            let (a, b) = (a as usize, b as usize);
            if a < n && b >= n {
                let (bi, ei) = self.leaves[a];
                let o = self.bounded[b - n];
                if !(self.options.lod && self.welded[a] && !self.obstacles[o].path.moves()) {
                    self.element_obstacle(bi, ei, o);
                }
            }
        }
        for o in 0..self.obstacles.len() {
            if self.obstacles[o].solid.aabb.is_none() {
                let fixed = self.options.lod && !self.obstacles[o].path.moves();
                for k in 0..n {
                    let (bi, ei) = self.leaves[k];
                    if !self.bodies[bi].active[ei]
                        || (fixed && self.welded[k])
                        || self.obstacles[o].solid.box_clear_of_plane(&self.boxes[k])
                    {
                        continue;
                    }
                    let (bi, ei) = self.leaves[k];
                    self.element_obstacle(bi, ei, o);
                }
            }
        }
    }

    pub(super) fn element_obstacle(&mut self, bi: usize, ei: usize, oi: usize) {
        let mut candidates = std::mem::take(&mut self.candidates);
        self.element_obstacle_with(bi, ei, oi, &mut candidates);
        self.candidates = candidates;
    }

    pub(super) fn element_obstacle_with(
        &mut self,
        bi: usize,
        ei: usize,
        oi: usize,
        candidates: &mut Vec<u32>,
    ) {
        let shape = self.options.skin_shape;
        let b = &mut self.bodies[bi];
        let e = &b.model.flesh.elements[ei];
        let frame = &b.model.frames[e.frame];
        let Some(body_idx) = frame.body else { return };
        let link_world = b.scratch.kinematics.pose_world[body_idx].compose(&frame.placement);
        let anchor_w = link_world.transform_point(&e.anchor);
        let o = &self.obstacles[oi].solid;
        let path = &self.obstacles[oi].path;
        let v_obs = path.velocity(self.t);
        // Velocity of the anchor against the obstacle, body frame, for the spring's rate.
        let anchor_b = frame.placement.transform_point(&e.anchor);
        let vel = b.scratch.kinematics.vel[body_idx];
        let rot_w = b.scratch.kinematics.pose_world[body_idx].rot;
        let v_anchor_b = vel.v + vel.w.cross(&anchor_b) - rot_w.transpose() * v_obs;
        // A bounded obstacle: only the springs whose rest boxes meet its box (a query of the
        // element's spring tree in its link frame); a half-space: all of them.
        match o.aabb {
            Some(bx) => b.shape.rest_springs[ei]
                .overlapping(&bx.transformed(&link_world.inverse()), candidates),
            None => {
                candidates.clear();
                candidates.extend(0..e.cylinders() as u32);
            }
        }
        for &i in candidates.iter() {
            let i = i as usize;
            let g = e.offset + i;
            // Tested at its rest length, like flesh against flesh: the contact's elastic energy
            // then starts from zero as the surface reaches the rest skin, whatever the free
            // oscillation has done to the spring (a retracted spring tested where it was
            // snapped onto the surface with energy from nowhere: measured, 0.05 J at once).
            let len = e.rest[i];
            let p_w = link_world.transform_point(&e.point(i, len));
            if let Some(bx) = o.aabb {
                let seg = Aabb {
                    min: anchor_w.inf(&p_w),
                    max: anchor_w.sup(&p_w),
                };
                if !seg.intersects(&bx) {
                    continue;
                }
            }
            let Some((f, normal)) = o
                .segment_entry_normal(&anchor_w, &p_w)
                .filter(|(f, _)| *f < 1.0)
            else {
                continue;
            };
            let new_len = f * len;
            b.now.in_contact = true;
            // The shape: a spring deformed this step (by another obstacle) is not deformed
            // again. The force below comes from each contact's own depth either way.
            if !b.now.locked[g] {
                // Held on the obstacle's surface, the spring shortens as fast as its anchor
                // moves towards it.
                let rate = -v_anchor_b.dot(&(frame.placement.rot * e.axes[i]));
                b.now
                    .deform(e, (i, new_len, rate), shape, &mut b.scratch.propagate);
            }
            self.contacts.push(Contact {
                body: bi,
                element: ei,
                cylinder: i,
                obstacle: oi,
                point: link_world.transform_point(&e.point(i, new_len)),
                force: Vec3::zeros(),
                depth: (len - new_len).max(0.0),
                normal,
            });
        }
    }
}
