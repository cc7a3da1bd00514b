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
    points: Vec<[f64; 3]>,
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
    pub fn new(points: &[Joints], max_speed: f64, max_accel: f64, v0: f64) -> Self {
        let points: Vec<[f64; 3]> = points.iter().map(|q| q.to_array()).collect();
        let mut at = vec![0.0];
        for w in points.windows(2) {
            let d = (0..3)
                .map(|i| (w[1][i] - w[0][i]).powi(2))
                .sum::<f64>()
                .sqrt();
            at.push(at.last().copied().unwrap_or(0.0) + d);
        }
        Self {
            points,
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
            return Joints::from_array(self.points.first().copied().unwrap_or([0.0; 3]));
        }
        let i = self.segment();
        let (a, b) = (self.points[i], self.points[i + 1]);
        let len = self.at[i + 1] - self.at[i];
        let t = if len > 0.0 {
            ((self.s - self.at[i]) / len).clamp(0.0, 1.0)
        } else {
            1.0
        };
        Joints::from_array(std::array::from_fn(|k| a[k] + t * (b[k] - a[k])))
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
        Joints::from_array(std::array::from_fn(|k| (b[k] - a[k]) / len * self.v))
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
            let speed = v.to_array().iter().map(|x| x * x).sum::<f64>().sqrt();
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
}
