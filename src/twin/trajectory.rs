//! Time-parameterisation of a joint-space polyline: the motors' targets
//! move along it at bounded speed and acceleration, without stopping at
//! its vertices.

use crate::kinematics::Joints;

/// Moves a target along a polyline of joint configurations.
///
/// Speed is measured as the Euclidean norm of the joint velocity (so no
/// joint exceeds it). It ramps up at the acceleration limit, and ramps down
/// in time to stop at the end of the polyline. Each step stops exactly on a
/// vertex when it would cross one, so the caller sees every vertex.
#[derive(Debug, Clone)]
pub struct Follower {
    points: Vec<Joints>,
    /// Arc length at each vertex.
    at: Vec<f64>,
    s: f64,
    v: f64,
    max_speed: f64,
    max_accel: f64,
    /// Index of the last vertex reached.
    reached: usize,
}

impl Follower {
    /// A follower starting at the first point of `points` with speed `v0`.
    #[must_use]
    pub fn new(points: &[Joints], max_speed: f64, max_accel: f64, v0: f64) -> Self {
        let mut at = vec![0.0];
        for w in points.windows(2) {
            at.push(at.last().copied().unwrap_or(0.0) + w[0].distance(w[1]));
        }
        Self {
            points: points.to_vec(),
            at,
            s: 0.0,
            v: v0.min(max_speed),
            max_speed,
            max_accel,
            reached: 0,
        }
    }

    /// Total length of the polyline (radians).
    pub fn length(&self) -> f64 {
        self.at.last().copied().unwrap_or(0.0)
    }

    /// Current speed.
    pub fn speed(&self) -> f64 {
        self.v
    }

    /// Index of the last vertex reached.
    pub fn reached(&self) -> usize {
        self.reached
    }

    /// Whether the target has come to rest at the end.
    pub fn done(&self) -> bool {
        self.s >= self.length() && self.reached + 1 >= self.points.len()
    }

    /// Advances by `dt`; returns the target and its velocity. Returns
    /// `true` in the third place when a vertex was reached in this step.
    pub fn advance(&mut self, dt: f64) -> (Joints, Joints, bool) {
        let remaining = self.length() - self.s;
        let brake = (2.0 * self.max_accel * remaining).sqrt();
        self.v = (self.v + self.max_accel * dt)
            .min(self.max_speed)
            .min(brake);
        let next = self
            .at
            .get(self.reached + 1)
            .copied()
            .unwrap_or(self.length());
        // A floor on the step keeps the last stretch of braking from
        // creeping towards the end forever.
        let step = (self.v * dt).max(1e-4 * dt);
        let mut hit = false;
        if self.s + step >= next && self.reached + 1 < self.points.len() {
            self.s = next;
            self.reached += 1;
            hit = true;
        } else {
            self.s = (self.s + step).min(self.length());
        }
        if self.reached + 1 >= self.points.len() {
            self.v = 0.0;
        }
        (self.position(), self.velocity(), hit)
    }

    fn segment(&self) -> usize {
        self.reached.min(self.points.len().saturating_sub(2))
    }

    /// The target now.
    pub fn position(&self) -> Joints {
        if self.points.len() < 2 {
            return self
                .points
                .first()
                .copied()
                .unwrap_or(Joints::new(0.0, 0.0, 0.0));
        }
        let i = self.segment();
        let (a, b) = (self.points[i], self.points[i + 1]);
        let len = self.at[i + 1] - self.at[i];
        let t = if len > 0.0 {
            ((self.s - self.at[i]) / len).clamp(0.0, 1.0)
        } else {
            1.0
        };
        a.lerp(b, t)
    }

    /// The target's velocity now (feed-forward for the motors).
    pub fn velocity(&self) -> Joints {
        if self.points.len() < 2 || self.v == 0.0 {
            return Joints::new(0.0, 0.0, 0.0);
        }
        let i = self.segment();
        let (a, b) = (self.points[i], self.points[i + 1]);
        let len = self.at[i + 1] - self.at[i];
        if len <= 0.0 {
            return Joints::new(0.0, 0.0, 0.0);
        }
        (b - a) / len * self.v
    }
}

/// The speed to enter polyline `points` with, coming from a target that
/// moved at `speed` along the segment `heading` (from, to) when the last
/// polyline was left: the component of that velocity along the new first
/// segment, never negative. The target's velocity then jumps by as little
/// as it can at the junction (a replan can turn the arm round), which is
/// what the motors' tracking error follows.
pub fn entry_speed(speed: f64, heading: Option<(Joints, Joints)>, points: &[Joints]) -> f64 {
    let (Some((from, to)), [first, second, ..]) = (heading, points) else {
        return speed;
    };
    let unit = |a: Joints, b: Joints| {
        let d = b - a;
        let n = d.norm();
        (n > 0.0).then(|| d / n)
    };
    match (unit(from, to), unit(*first, *second)) {
        (Some(u), Some(w)) => speed * u.dot(w).max(0.0),
        _ => speed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn visits_every_vertex_respects_limits_and_stops_at_the_end() {
        let pts: Vec<Joints> = (0..20)
            .map(|i| Joints::new(0.035 * i as f64, 0.01 * (i % 3) as f64, 0.0))
            .collect();
        let mut f = Follower::new(&pts, 1.0, 3.0, 0.0);
        let dt = 1.0 / 240.0;
        let (mut hits, mut last_v, mut ticks) = (0, 0.0, 0);
        while !f.done() {
            let (_, v, hit) = f.advance(dt);
            hits += hit as usize;
            let speed = v.norm();
            assert!(speed <= 1.0 + 1e-9);
            assert!(f.speed() - last_v <= 3.0 * dt + 1e-9, "acceleration bound");
            last_v = f.speed();
            ticks += 1;
            assert!(ticks < 10_000, "never finished");
        }
        assert_eq!(hits, 19);
        let end = f.position().to_array();
        assert!((end[0] - 0.035 * 19.0).abs() < 1e-12);
        // No stop-and-go: somewhere in the middle it cruises at full speed.
        let mut g = Follower::new(&pts, 1.0, 3.0, 0.0);
        let max = (0..200)
            .map(|_| {
                g.advance(dt);
                g.speed()
            })
            .fold(0.0, f64::max);
        assert!(max > 0.5, "max speed {max}");
    }

    #[test]
    fn a_new_polyline_is_entered_with_the_velocity_along_it() {
        let q = |a: f64, b: f64| Joints::new(a, b, 0.0);
        let heading = Some((q(0.0, 0.0), q(1.0, 0.0)));
        let straight = [q(1.0, 0.0), q(2.0, 0.0)];
        let square = [q(1.0, 0.0), q(1.0, 1.0)];
        let back = [q(1.0, 0.0), q(0.0, 0.0)];
        let diagonal = [q(1.0, 0.0), q(2.0, 1.0)];
        assert_eq!(entry_speed(0.8, heading, &straight), 0.8);
        assert_eq!(entry_speed(0.8, heading, &square), 0.0);
        assert_eq!(entry_speed(0.8, heading, &back), 0.0);
        assert!((entry_speed(0.8, heading, &diagonal) - 0.8 / 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(entry_speed(0.8, None, &square), 0.8);
    }
}
