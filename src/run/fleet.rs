//! A fleet's run: the robots of `[[robots]]` in one simulated world, each
//! with its own services (localizer, navigator) built from the scenario's
//! sections and its own goals, its own evaluation against its truth, and
//! the fleet's figures: contacts between robots and their smallest
//! separation. The top of the report is the first robot's (observers see
//! it as a one-robot run's, and the other robots through the members they
//! bring: [`RunObserver::member`]); `fleet` holds every robot's.

use std::time::Instant;

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::eval::coverage::Coverage;
use crate::eval::evaluation::Evaluation;
use crate::eval::expect::{Checked, Expectations};
use crate::eval::ground_truth::GroundTruth;
use crate::eval::report::MissionReport;
use crate::msg::{Message, Time, Twist};
use crate::robot::RobotModel;
use crate::robot::interface::RobotInterface;
use crate::run::fleet_report::{FleetReport, MemberReport};
use crate::run::observe::{RunObserver, RunView};
use crate::run::odometry_tally::OdometryTally;
use crate::run::report::{PoseError, Report, Timing, Verdict};
use crate::run::scenario::Scenario;
use crate::run::scenario::fleet::{Coordination, DEFAULT_SURVEY_OVERLAP, FleetRobot};
use crate::services::fleet::coordinator::Coordinator;
use crate::services::fleet::partition::partition;
use crate::services::fleet::prioritised::Request;
use crate::services::mission::Mission;
use crate::services::plan::goal::FieldOracle;
use crate::services::survey::spec::SurveyMode;
use crate::sim::Simulator;
use crate::sim::true_world::TrueWorld;
use crate::world::grid::OccupancyGrid;

/// How often the clearances and the robots' separation are measured, s.
const MEASURE_PERIOD: f64 = 0.1;

/// What the default separation of coordinated routes adds to the reach it
/// must clear, m: the followers' corners stray up to 0.08 m from the cells.
const SEPARATION_MARGIN: f64 = 0.1;

/// One robot's services and evaluation.
struct Crew {
    mission: Mission,
    evaluation: Evaluation,
    inbox: Vec<Message>,
    tally: OdometryTally,
}

/// The seed of robot `index`'s services: the scenario's for the first, and
/// apart from it for the others.
fn member_seed(seed: u64, index: usize) -> u64 {
    seed.wrapping_add((index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// Runs the fleet of `scenario`, shown to `observers` (and their members).
pub fn run(scenario: &Scenario, observers: &mut [&mut dyn RunObserver]) -> Result<Report> {
    let mut fleet = FleetRun::new(scenario)?;
    fleet.begin(observers)?;
    while fleet.seconds() < scenario.duration - 1e-9 {
        if let Some(signal) = crate::base::interrupt::requested() {
            return Err(Error::Interrupted(signal));
        }
        fleet.step(observers)?;
    }
    fleet.finish(observers)
}

/// A fleet's run in progress, one step at a time: the headless runner
/// steps it as fast as it can, `navtwin serve` paces it and feeds each
/// robot what its clients send.
///
/// Its observers see the first robot as a one-robot run shows its robot;
/// those that watch every robot bring an observer for each other robot
/// along ([`RunObserver::member`]), shown that robot the same way.
pub struct FleetRun<'a> {
    scenario: &'a Scenario,
    world: TrueWorld,
    models: Vec<RobotModel>,
    sim: Simulator,
    crew: Vec<Crew>,
    coordinator: Option<Coordinator>,
    next_measure: f64,
    min_separation: Option<f64>,
    next_event: usize,
    wall: Instant,
}

/// One robot of a fleet, to act on between steps (a client's message).
pub struct Member<'f> {
    /// The fleet's scenario.
    pub scenario: &'f Scenario,
    /// The world, with its truth.
    pub world: &'f TrueWorld,
    /// The robot's model.
    pub model: &'f RobotModel,
    /// Its services, holding the fleet's map while the member is lent.
    pub mission: &'f mut Mission,
    /// The run's clock.
    pub now: Time,
}

impl<'a> FleetRun<'a> {
    /// Loads the world and every robot of `scenario`, places them at their
    /// starts, builds each robot's services and, when coordinated, plans
    /// every robot's goals at once.
    pub fn new(scenario: &'a Scenario) -> Result<FleetRun<'a>> {
        let world = TrueWorld::load(&scenario.world)?;
        let robots = &scenario.robots;
        let models = robots
            .iter()
            .map(|r| RobotModel::load(&r.robot))
            .collect::<Result<Vec<_>>>()?;
        let sim = build(scenario, &world, &models)?;
        let regions = survey_regions(scenario, &world, &models)?;
        let mut crew = Vec::with_capacity(robots.len());
        for (i, r) in robots.iter().enumerate() {
            let mut spec = scenario.mission.clone();
            spec.navigation.goals = r.goals.clone();
            if r.mode.is_some() {
                spec.navigation.mode = r.mode;
            }
            if let (Some(survey), Some(regions)) = (spec.survey.as_mut(), regions.as_ref()) {
                survey.region = Some(regions[i].clone());
            }
            if i > 0 {
                // The first robot's services hold the fleet's one map.
                spec.mapping = None;
            }
            let stop = &mut spec.navigation.obstacle_stop;
            if stop.turn_clearance.is_none() {
                stop.turn_clearance = Some(models[i].footprint.circumscribed_radius());
            }
            let oracle = world
                .true_field()
                .map(|f| Box::new(f.clone()) as Box<dyn FieldOracle>);
            let seed = member_seed(scenario.seed, i);
            let mut mission = Mission::new(&spec, &world, &models[i], r.start, seed, oracle)
                .map_err(|e| {
                    Error::invalid(&scenario.path, format!("robots[{i}]"), e.to_string())
                })?;
            mission.set_map_source(i);
            let evaluation = Evaluation::new(
                r.start,
                mission.estimate(),
                mission.grid().clone(),
                models[i].mag_mount.z,
                Coverage::of_survey(&scenario.mission, &world, &models[i])?,
            );
            crew.push(Crew {
                mission,
                evaluation,
                inbox: Vec::new(),
                tally: OdometryTally::default(),
            });
        }
        let coordinator = match scenario.fleet.coordination {
            Coordination::None => None,
            Coordination::Prioritised => Some(coordinate(scenario, &world, &models, &mut crew)?),
        };
        Ok(FleetRun {
            scenario,
            world,
            models,
            sim,
            crew,
            coordinator,
            next_measure: 0.0,
            min_separation: None,
            next_event: 0,
            wall: Instant::now(),
        })
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &'a Scenario {
        self.scenario
    }

    /// How many robots.
    pub fn robot_count(&self) -> usize {
        self.crew.len()
    }

    /// The run's clock.
    pub fn now(&self) -> Time {
        self.sim.now()
    }

    /// Seconds since the run started.
    pub fn seconds(&self) -> f64 {
        self.sim.seconds()
    }

    /// The messages robot `k`'s last step brought.
    pub fn messages(&self, k: usize) -> &[Message] {
        self.crew.get(k).map_or(&[][..], |c| &c.inbox)
    }

    /// Robot `k`'s model.
    pub fn model(&self, k: usize) -> &RobotModel {
        &self.models[k]
    }

    /// What observers of robot `k` may look at now (its services, when
    /// `services`; none once the run is reported).
    pub fn view(&self, k: usize) -> RunView<'_> {
        self.view_of(k, true)
    }

    fn view_of(&self, k: usize, services: bool) -> RunView<'_> {
        let crew = self.crew.get(k).filter(|_| services);
        let odom = crew.map_or(Pose2::default(), |c| c.tally.last_odom);
        RunView {
            scenario: self.scenario,
            world: &self.world,
            now: self.sim.now(),
            robot: &self.models[k],
            truth: Some(self.sim.rig(k).truth().into()),
            sim: Some(&self.sim),
            mission: crew.map(|c| &c.mission),
            odometry: self.scenario.robots[k].start.compose(&odom),
        }
    }

    /// Lends robot `k` (with the fleet's map) to `f`; none when there is
    /// no such robot.
    pub fn with_member<R>(&mut self, k: usize, f: impl FnOnce(Member<'_>) -> R) -> Option<R> {
        if k >= self.crew.len() {
            return None;
        }
        hand_map(&mut self.crew, k);
        let out = f(Member {
            scenario: self.scenario,
            world: &self.world,
            model: &self.models[k],
            mission: &mut self.crew[k].mission,
            now: self.sim.now(),
        });
        hand_map(&mut self.crew, k);
        Some(out)
    }

    /// Sends every robot zero velocity (a served run's end).
    pub fn stop_robots(&mut self) {
        for k in 0..self.crew.len() {
            self.sim.member(k).send_command(Twist::default());
        }
    }

    /// Shows the run's start to every observer.
    pub fn begin(&mut self, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        let n = self.crew.len();
        show(observers, 0..n, |o, k| o.begin(&self.view(k)))
    }

    /// One step: due timeline events, the world's physics, each robot's
    /// services (with the fleet's map lent to them) and evaluation, the
    /// fleet's measures; then every observer sees it.
    pub fn step(&mut self, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        let scenario = self.scenario;
        while let Some(event) = scenario
            .timeline
            .get(self.next_event)
            .filter(|e| e.at <= self.sim.seconds() + 1e-9)
        {
            fire(
                scenario,
                self.next_event,
                &mut self.sim,
                &mut self.crew,
                &self.world,
            )?;
            let robots = match event
                .robot
                .as_deref()
                .and_then(|name| scenario.robots.iter().position(|r| r.name == name))
            {
                Some(k) => k..k + 1,
                None => 0..self.crew.len(),
            };
            show(observers, robots, |o, k| {
                o.action(&self.view(k), &event.action)
            })?;
            self.next_event += 1;
        }
        self.sim.step();
        let t = self.sim.seconds();
        for i in 0..self.crew.len() {
            hand_map(&mut self.crew, i);
            let cmd = self.robot_step(i);
            hand_map(&mut self.crew, i);
            if let Some(cmd) = cmd? {
                show(observers, i..i + 1, |o, _| o.command(t, &cmd))?;
            }
        }
        if t >= self.next_measure {
            for (i, c) in self.crew.iter_mut().enumerate() {
                c.evaluation
                    .on_clearance(self.sim.physics().clearance(i, 1.0));
            }
            self.min_separation = smallest_separation(&self.sim).map_or(self.min_separation, |s| {
                Some(self.min_separation.map_or(s, |m: f64| m.min(s)))
            });
            self.next_measure += MEASURE_PERIOD;
        }
        let n = self.crew.len();
        show(observers, 0..n, |o, k| {
            o.step(&self.view(k), &self.crew[k].inbox)
        })
    }

    /// Robot `i`'s messages into its services and, at their tick, its
    /// command out (returned) and its evaluation.
    fn robot_step(&mut self, i: usize) -> Result<Option<Twist>> {
        let c = &mut self.crew[i];
        c.inbox.clear();
        self.sim.member(i).take_messages(&mut c.inbox);
        c.tally.take(&c.inbox);
        let mut tick = false;
        for m in &c.inbox {
            tick |= c.mission.on_message(m)?;
            c.evaluation.on_message(m, c.mission.just_published());
        }
        if !tick {
            return Ok(None);
        }
        let mut cmd = c.mission.tick(self.sim.now(), &self.world)?;
        if let Some(k) = self.coordinator.as_mut() {
            let reached = c
                .mission
                .finished_goals()
                .iter()
                .take_while(|g| g.reached)
                .count();
            k.reached(i, reached);
            k.observe(i, &c.mission.estimate());
            cmd = k.gate(i, cmd);
        }
        self.sim.member(i).send_command(cmd);
        let truth = GroundTruth::from(self.sim.rig(i).truth());
        c.evaluation
            .on_tick(self.sim.seconds(), &c.mission, &truth, &self.world);
        Ok(Some(cmd))
    }

    /// Ends the run: the map's last solve, every robot's report and
    /// expectations and the fleet's, shown to every observer.
    pub fn finish(mut self, observers: &mut [&mut dyn RunObserver]) -> Result<Report> {
        for c in self.crew.iter_mut() {
            c.mission.solve_map()?;
        }
        let n = self.crew.len();
        show(observers, 0..n, |o, k| o.last_step(&self.view(k)))?;
        let crew = std::mem::take(&mut self.crew);
        let measured = Measured {
            min_separation_m: self.min_separation,
            coordinator: self.coordinator.take(),
            wall: self.wall,
        };
        let report = report(
            self.scenario,
            &self.world,
            &self.sim,
            &self.models,
            crew,
            measured,
        )?;
        show(observers, 0..n, |o, k| {
            o.finish(&self.view_of(k, false), &report)
        })?;
        Ok(report)
    }
}

/// Shows robots `robots` to every observer: robot 0 to the observer
/// itself, robot `k` to the member it brings along for it, if any.
fn show(
    observers: &mut [&mut dyn RunObserver],
    robots: std::ops::Range<usize>,
    mut f: impl FnMut(&mut dyn RunObserver, usize) -> Result<()>,
) -> Result<()> {
    for o in observers.iter_mut() {
        for k in robots.clone() {
            if k == 0 {
                f(&mut **o, 0)?;
            } else if let Some(member) = o.member(k) {
                f(member, k)?;
            }
        }
    }
    Ok(())
}

/// Carries out timeline event `k`: an obstacle in the world, or what it
/// asks of its robot's services; errors name the event.
fn fire(
    scenario: &Scenario,
    k: usize,
    sim: &mut Simulator,
    crew: &mut [Crew],
    world: &TrueWorld,
) -> Result<()> {
    let event = &scenario.timeline[k];
    let in_timeline =
        |e: Error| Error::invalid(&scenario.path, format!("timeline[{k}]"), e.to_string());
    crate::run::timeline::apply_to_world(sim, &event.action).map_err(in_timeline)?;
    if let Some(i) = event
        .robot
        .as_ref()
        .and_then(|name| scenario.robots.iter().position(|r| &r.name == name))
    {
        let now = sim.now();
        hand_map(crew, i);
        crate::run::timeline::apply_to_mission(&mut crew[i].mission, &event.action, now, world)
            .map_err(in_timeline)?;
        hand_map(crew, i);
    }
    Ok(())
}

/// Hands the fleet's one online map between the first robot's services
/// (which hold it, and which observers and the report see) and robot
/// `i`'s: there to take robot `i`'s messages and tick, and back after. So
/// each robot's readings feed it, at the pose that robot believes, and
/// each robot's goals and localizer read it.
fn hand_map(crew: &mut [Crew], i: usize) {
    if i == 0 || i >= crew.len() {
        return;
    }
    let (first, rest) = crew.split_at_mut(i);
    first[0].mission.swap_map(&mut rest[0].mission);
}

/// A cooperative lawnmower survey's parts of the floor, one per robot in
/// `[[robots]]` order (`services::fleet::partition`, on the first robot's
/// planning grid, overlapping by `[fleet] survey_overlap_m`): each
/// robot's lanes and ways keep to its own. None without a lawnmower survey.
fn survey_regions(
    scenario: &Scenario,
    world: &TrueWorld,
    models: &[RobotModel],
) -> Result<Option<Vec<OccupancyGrid>>> {
    if !scenario
        .mission
        .survey
        .as_ref()
        .is_some_and(|s| s.mode == SurveyMode::Lawnmower)
    {
        return Ok(None);
    }
    let grid = Mission::planning_grid(&scenario.mission, world, &models[0])?;
    let starts: Vec<(f64, f64)> = scenario
        .robots
        .iter()
        .map(|r| (r.start.x, r.start.y))
        .collect();
    let overlap = scenario
        .fleet
        .survey_overlap_m
        .unwrap_or(DEFAULT_SURVEY_OVERLAP);
    Ok(Some(partition(&grid, &starts, overlap)))
}

/// Plans every robot's goals at once and hands each its routes; the
/// scenario's `[fleet]` is named when no priority order gives every robot
/// a route. The planner sees each robot's own estimate, never its truth.
fn coordinate(
    scenario: &Scenario,
    world: &TrueWorld,
    models: &[RobotModel],
    crew: &mut [Crew],
) -> Result<Coordinator> {
    let mut requests = Vec::with_capacity(crew.len());
    for (c, r) in crew.iter_mut().zip(&scenario.robots) {
        let start = c.mission.estimate();
        let goals = c.mission.goal_points(world).map_err(|e| {
            Error::invalid(&scenario.path, format!("{}.goals", r.name), e.to_string())
        })?;
        requests.push(Request {
            name: r.name.clone(),
            start: (start.x, start.y),
            goals,
        });
    }
    // The widest robot's grid keeps every robot off the walls.
    let widest = (0..crew.len())
        .max_by(|&a, &b| {
            let r = |i: usize| models[i].footprint.circumscribed_radius();
            r(a).total_cmp(&r(b))
        })
        .unwrap_or(0);
    let separation = scenario
        .fleet
        .separation_m
        .unwrap_or_else(|| default_separation(scenario, models));
    let coordinator = Coordinator::plan(crew[widest].mission.grid(), &requests, separation)
        .map_err(|why| Error::invalid(&scenario.path, "fleet.coordination", why))?;
    for (i, c) in crew.iter_mut().enumerate() {
        c.mission.set_routes(coordinator.legs(i).to_vec());
    }
    Ok(coordinator)
}

/// The distance coordinated routes keep between robots' centres by
/// default: two robots' circumscribed radii or, with the obstacle stop
/// on, as far as a robot's stop reaches into another's body (the stop
/// distance beyond its LiDAR, the LiDAR's offset from the centre, the
/// other's radius), so that no stop waits on a robot the plan lets by;
/// and a margin.
fn default_separation(scenario: &Scenario, models: &[RobotModel]) -> f64 {
    let radius = models
        .iter()
        .map(|m| m.footprint.circumscribed_radius())
        .fold(0.0, f64::max);
    let lidar = models
        .iter()
        .map(|m| m.scan_mount.x.hypot(m.scan_mount.y))
        .fold(0.0, f64::max);
    let stop = &scenario.mission.navigation.obstacle_stop;
    let reach = if stop.enabled {
        stop.stop_distance + lidar + radius
    } else {
        0.0
    };
    (2.0 * radius).max(reach) + SEPARATION_MARGIN
}

/// What the run measured besides the robots' own reports.
struct Measured {
    min_separation_m: Option<f64>,
    coordinator: Option<Coordinator>,
    wall: Instant,
}

/// The world with every robot at its start; a start in a solid, or a
/// footprint over a wall or another robot, is named.
fn build(scenario: &Scenario, world: &TrueWorld, models: &[RobotModel]) -> Result<Simulator> {
    let robots = &scenario.robots;
    let bad =
        |i: usize, why: String| Error::invalid(&scenario.path, format!("robots[{i}].start"), why);
    for (i, r) in robots.iter().enumerate() {
        if !world.is_free(r.start.x, r.start.y) {
            return Err(bad(
                i,
                format!(
                    "({}, {}) is outside the world or inside a solid",
                    r.start.x, r.start.y
                ),
            ));
        }
    }
    let first: &FleetRobot = &robots[0];
    let mut sim = Simulator::new(
        world,
        &models[0],
        first.start,
        &scenario.physics,
        &scenario.sensors,
        scenario.seed,
    )
    .map_err(|e| Error::invalid(&scenario.path, "physics/sensors", e.to_string()))?;
    for (i, r) in robots.iter().enumerate().skip(1) {
        sim.add_robot(
            &r.name,
            &models[i],
            r.start,
            &scenario.sensors,
            scenario.seed,
        )
        .map_err(|e| bad(i, e.to_string()))?;
    }
    // From the last: of two robots on each other, the later one is named.
    for (i, r) in robots.iter().enumerate().rev() {
        if sim.physics().footprint_overlaps(i) {
            return Err(bad(
                i,
                format!(
                    "{}'s footprint at ({}, {}) overlaps a solid or another robot",
                    r.name, r.start.x, r.start.y
                ),
            ));
        }
    }
    Ok(sim)
}

/// The smallest distance between two robots' footprints now, m.
fn smallest_separation(sim: &Simulator) -> Option<f64> {
    let n = sim.robot_count();
    (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .map(|(i, j)| sim.physics().separation(i, j))
        .reduce(f64::min)
}

/// Each robot's expectations, named after it. The goals' expectations are
/// each goal-driving robot's (field goals' each field-goal-driving
/// robot's), unless no robot has such goals: then every robot fails them.
fn member_expectations(expect: &Expectations, members: &[MemberReport]) -> Vec<Checked> {
    let goals_of = |m: &MemberReport| {
        let goals = &m.mission.goals;
        (!goals.is_empty(), goals.iter().any(|g| g.field.is_some()))
    };
    let any_goals = members.iter().any(|m| goals_of(m).0);
    let any_field_goals = members.iter().any(|m| goals_of(m).1);
    let mut out = Vec::new();
    for m in members {
        let mut own = expect.clone();
        let (has_goals, has_field_goals) = goals_of(m);
        if any_goals && !has_goals {
            (own.reach_all_goals, own.max_time_s) = (None, None);
        }
        if any_field_goals && !has_field_goals {
            (own.field_goal_margin_ut, own.field_goal_within_m) = (None, None);
        }
        let mission = Some(&m.mission);
        let checked = crate::eval::expect::evaluate(&own, mission, Some(m.collisions));
        let field_goals = crate::eval::survey_expect::evaluate_field_goals(&own, mission);
        for mut e in checked.into_iter().chain(field_goals) {
            e.name = format!("{}: {}", m.name, e.name);
            out.push(e);
        }
    }
    out
}

/// The fleet's report: the first robot's at the top, every robot's in
/// `fleet`, each robot's expectations named after it.
fn report(
    scenario: &Scenario,
    world: &TrueWorld,
    sim: &Simulator,
    models: &[RobotModel],
    crew: Vec<Crew>,
    measured: Measured,
) -> Result<Report> {
    let Measured {
        min_separation_m,
        coordinator,
        wall,
    } = measured;
    let tally = crew[0].tally;
    let mut coverage: Option<Coverage> = None;
    let mut members = Vec::with_capacity(crew.len());
    for (i, (c, r)) in crew.into_iter().zip(&scenario.robots).enumerate() {
        let truth = GroundTruth::from(sim.rig(i).truth());
        let mut mission =
            MissionReport::new(c.mission.finish(world)?, world, models[i].mag_mount.z);
        match (coverage.as_mut(), c.evaluation.coverage()) {
            (Some(all), Some(own)) => all.add(own),
            (None, own) => coverage = own.cloned(),
            (Some(_), None) => {}
        }
        c.evaluation.fill(&mut mission, &truth);
        let contacts = sim.rig(i).contacts();
        members.push(MemberReport {
            name: r.name.clone(),
            final_truth: truth.pose,
            distance_m: truth.distance,
            collisions: contacts.collisions,
            robot_collisions: contacts.robot_collisions,
            holds: coordinator.as_ref().map(|k| k.holds(i)),
            mission,
        });
    }
    let mut expectations = member_expectations(&scenario.expect, &members);
    let first = sim.rig(0).truth();
    let odometry = scenario.robots[0].start.compose(&tally.last_odom);
    let wall_s = wall.elapsed().as_secs_f64();
    let robot_contacts = members.iter().map(|m| m.robot_collisions).sum();
    expectations.extend(crate::eval::expect::evaluate_fleet(
        &scenario.expect,
        Some(robot_contacts),
        min_separation_m,
    ));
    let survey_coverage = coverage.as_ref().map(Coverage::fraction);
    expectations.extend(crate::eval::survey_expect::evaluate_survey(
        &scenario.expect,
        &crate::eval::survey_expect::Gathered {
            mapping: members[0].mission.mapping.as_ref(),
            readings: members.iter().map(|m| m.mission.readings).sum(),
            coverage: survey_coverage,
        },
    ));
    // When the last survey ended: none while one still ran.
    let survey_ends: Option<Vec<f64>> = members
        .iter()
        .map(|m| m.mission.survey.as_ref().and_then(|s| s.finished_at_s))
        .collect();
    let survey_finished_s = survey_ends.and_then(|e| e.into_iter().reduce(f64::max));
    let verdict = Verdict::of(&expectations);
    Ok(Report {
        scenario: scenario.name.clone(),
        world: world.name.clone(),
        robot: models[0].name.clone(),
        seed: scenario.seed,
        simulated_s: sim.seconds(),
        final_truth: Some(first.pose.into()),
        final_odometry: odometry.into(),
        odometry_error: Some(PoseError::between(&odometry, &first.pose)),
        distance_m: Some(first.distance),
        odometry_distance_m: tally.distance,
        collisions: Some(members[0].collisions),
        max_penetration_m: Some(sim.rig(0).contacts().max_penetration),
        messages: tally.counts,
        link: None,
        mission: Some(members[0].mission.clone()),
        expectations,
        verdict,
        timing: Timing {
            wall_s,
            real_time_factor: sim.seconds() / wall_s.max(1e-9),
            map_solve_mean_s: None,
            map_solve_max_s: None,
            filter_update_ms: None,
        },
        fleet: Some(FleetReport {
            robots: members,
            min_separation_m,
            robot_contacts,
            survey_coverage,
            survey_finished_s,
            priority: coordinator.as_ref().map(|k| {
                k.order()
                    .iter()
                    .map(|&i| scenario.robots[i].name.clone())
                    .collect()
            }),
        }),
    })
}
