//! Your planner in the twin: a planner written outside the crate, against
//! its public API only, checked for conformance and then swept against
//! `mpaa` over generated layouts of hidden boxes, with the comparison
//! table printed and the runs written as an OMPL benchmark log.
//!
//! The planner is weighted A* (ε = 1.5): A* whose heuristic counts one and
//! a half times, which expands fewer states and may return a path up to
//! 1.5 times the cheapest. Run it from anywhere with
//!
//!     cargo run --release --example custom_planner [OUT.log] [--layouts N] [--jobs N]
//!
//! (by default 50 layouts of `scenes/seed.toml`, the log into the system's
//! temporary folder), then read the log with OMPL's
//! `ompl_benchmark_statistics OUT.log -d OUT.db` or Planner Arena.
//! `docs/custom_planners.md` explains the pieces.

use armtwin::batch::ompl::{self, Provenance};
use armtwin::batch::progress::Silent;
use armtwin::batch::shard::Shard;
use armtwin::batch::sweep::{self, SweepOptions};
use armtwin::planning::conformance::Conformance;
use armtwin::planning::{
    CollisionOracle, CustomPlanner, EdgeChange, Goal, Lattice, Outcome, Plan, Planner,
    PlannerChoice, StateId,
};
use armtwin::scene::PlannerKind;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::path::PathBuf;
use std::time::Instant;

/// Weighted A*: f = g + ε h, from scratch at every plan.
struct WeightedAstar {
    lattice: Lattice,
    goal: Goal,
    epsilon: f64,
    max_expansions: u64,
    /// Per state: the search that last touched it, its cost so far, its
    /// parent and whether it is closed. Stamped, so that a new search
    /// resets them in constant time.
    stamp: Vec<u32>,
    search: u32,
    g: Vec<f64>,
    parent: Vec<StateId>,
    closed: Vec<bool>,
    expanded: Vec<StateId>,
    neighbors: Vec<StateId>,
}

impl WeightedAstar {
    fn new(lattice: &Lattice, goal: Goal, max_expansions: u64, epsilon: f64) -> Self {
        let n = lattice.len();
        Self {
            lattice: lattice.clone(),
            goal,
            epsilon,
            max_expansions,
            stamp: vec![0; n],
            search: 0,
            g: vec![f64::INFINITY; n],
            parent: vec![0; n],
            closed: vec![false; n],
            expanded: Vec::new(),
            neighbors: Vec::with_capacity(26),
        }
    }

    /// Brings state `s` into the current search.
    fn touch(&mut self, s: StateId) {
        let i = s as usize;
        if self.stamp[i] != self.search {
            self.stamp[i] = self.search;
            self.g[i] = f64::INFINITY;
            self.closed[i] = false;
        }
    }

    fn failed(outcome: Outcome, expansions: u64) -> Plan {
        Plan {
            outcome,
            path: Vec::new(),
            cost: f64::INFINITY,
            expansions,
            time_s: 0.0,
        }
    }

    fn search(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        self.search = self.search.wrapping_add(1);
        if self.search == 0 {
            // Wrapped around: every stamp is stale again.
            self.stamp.fill(u32::MAX);
            self.search = 1;
        }
        self.expanded.clear();
        if !oracle.state_free(start) {
            return Self::failed(Outcome::Unreachable, 0);
        }
        // Costs are non-negative, so their bits order as they do.
        let mut open = BinaryHeap::new();
        self.touch(start);
        self.g[start as usize] = 0.0;
        let h = self.goal.cost_to_go(&self.lattice, start);
        open.push(Reverse(((self.epsilon * h).to_bits(), h.to_bits(), start)));
        let mut expansions = 0;
        while let Some(Reverse((_, _, s))) = open.pop() {
            let i = s as usize;
            if self.closed[i] {
                continue;
            }
            self.closed[i] = true;
            expansions += 1;
            self.expanded.push(s);
            if self.goal.contains(s) {
                let mut path = vec![s];
                while *path.last().unwrap() != start {
                    path.push(self.parent[*path.last().unwrap() as usize]);
                }
                path.reverse();
                return Plan {
                    outcome: Outcome::Found,
                    path,
                    cost: self.g[i],
                    expansions,
                    time_s: 0.0,
                };
            }
            if expansions >= self.max_expansions {
                return Self::failed(Outcome::GaveUp, expansions);
            }
            self.lattice.neighbors(s, &mut self.neighbors);
            for k in 0..self.neighbors.len() {
                let n = self.neighbors[k];
                self.touch(n);
                if self.closed[n as usize] {
                    continue;
                }
                let c = oracle.edge_cost(s, n);
                if !c.is_finite() {
                    continue;
                }
                let tentative = self.g[i] + c;
                if tentative < self.g[n as usize] {
                    let h = self.goal.cost_to_go(&self.lattice, n);
                    // Infinite only where the table alone cuts `n` off.
                    if h.is_infinite() {
                        continue;
                    }
                    self.g[n as usize] = tentative;
                    self.parent[n as usize] = s;
                    let f = tentative + self.epsilon * h;
                    open.push(Reverse((f.to_bits(), h.to_bits(), n)));
                }
            }
        }
        Self::failed(Outcome::Unreachable, expansions)
    }
}

impl Planner for WeightedAstar {
    fn name(&self) -> &str {
        "wastar-1.5"
    }

    fn plan(&mut self, oracle: &mut CollisionOracle, start: StateId) -> Plan {
        // No need to time it: the twin times each call.
        self.search(oracle, start)
    }

    fn update(&mut self, _oracle: &mut CollisionOracle, _changes: &[EdgeChange]) {
        // Every plan starts afresh and asks the oracle: nothing to repair.
    }

    fn expanded(&self) -> &[StateId] {
        &self.expanded
    }

    fn retarget(&mut self, goal: Goal) {
        self.goal = goal;
        self.expanded.clear();
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut log_path = None;
    let mut layouts = 50;
    let mut jobs = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--layouts" => layouts = args.next().ok_or("--layouts needs a number")?.parse()?,
            "--jobs" => jobs = Some(args.next().ok_or("--jobs needs a number")?.parse()?),
            _ => log_path = Some(PathBuf::from(arg)),
        }
    }
    let log_path =
        log_path.unwrap_or_else(|| std::env::temp_dir().join("armtwin-custom-planner.log"));

    // The planner, under its name; weighted A* is not optimal, and its
    // goals carry the free-space cost-to-go, as mpaa's do.
    let wastar = CustomPlanner::new("wastar-1.5", |lattice, goal, max_expansions| {
        Box::new(WeightedAstar::new(lattice, goal, max_expansions, 1.5)) as Box<dyn Planner>
    })?
    .with_free_space_heuristic(true);

    // First the conformance check: valid paths, honest verdicts,
    // determinism (optimality is not claimed, so it is only measured).
    let started = Instant::now();
    let conformance = Conformance::new().check_choice(&PlannerChoice::from(wastar.clone()))?;
    println!(
        "conformance: {} passed in {:.1} s: {conformance}",
        wastar.name(),
        started.elapsed().as_secs_f64()
    );

    // Then the sweep: the same layouts for both planners.
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/seed.toml");
    let options = SweepOptions::new(scene, layouts)
        .with_planners(vec![PlannerKind::Mpaa.into(), wastar.into()])
        .with_jobs(jobs);
    let started = Instant::now();
    let result = sweep::sweep(&options, Shard::WHOLE, &Silent)?;
    println!(
        "sweep: {} runs in {:.1} s",
        result.rows.len(),
        started.elapsed().as_secs_f64()
    );
    print!("{result}");

    // The two planners layout by layout.
    let (mut both, mut cost_ratio, mut expansion_ratio) = (0, 0.0, 0.0);
    for pair in result.rows.chunks(2) {
        if let [m, w] = pair
            && m.reached
            && w.reached
        {
            both += 1;
            cost_ratio += w.path_length_m / m.path_length_m;
            expansion_ratio += w.expansions as f64 / m.expansions.max(1) as f64;
        }
    }
    if both > 0 {
        println!(
            "placed by both: {both} layouts; wastar-1.5 against mpaa, mean per layout: path length {:.3}x, expansions {:.3}x",
            cost_ratio / both as f64,
            expansion_ratio / both as f64
        );
    }

    std::fs::write(
        &log_path,
        ompl::benchmark_log(&result, &Provenance::here_and_now()),
    )?;
    println!("ompl log: {}", log_path.display());
    Ok(())
}
