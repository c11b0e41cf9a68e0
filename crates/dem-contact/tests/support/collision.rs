//! The validation harness of the tests and the collision examples: one binary impact,
//! run through `World` itself, measured as a calibration case (restitution, contact
//! duration, maximum overlap, tangential behaviour), and the analytic solutions it is
//! checked against. Shared as a file: tests use it as `mod support;`, examples include
//! it with `#[path = "../tests/support/collision.rs"]`.

use dem_contact::{
    ContactLaw, DemError, Dimension, Integrator, Par, Particles, Wall, World, WorldSettings,
};

/// A head-on or oblique impact of two equal spheres, or of one sphere on a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impact {
    /// The contact law.
    pub law: ContactLaw,
    /// Sphere radius (m).
    pub radius: f64,
    /// Sphere density (kg/m³).
    pub density: f64,
    /// Impact speed (m/s): the relative speed of the two centres, or the speed towards
    /// the wall.
    pub speed: f64,
    /// Angle between the velocity and the contact normal (degrees), 0 = head-on.
    pub angle_deg: f64,
    /// Against a wall instead of a second sphere.
    pub wall: bool,
    /// Steps per collision time (`dt = t_c / n`).
    pub steps_per_collision: f64,
    /// Time integrator.
    pub integrator: Integrator,
}

/// What [`Impact::run`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactReport {
    /// Normal coefficient of restitution: `−v_n' / v_n` of the relative centre velocity.
    pub restitution: f64,
    /// Contact duration (s), from the overlap's zero crossings (linearly interpolated).
    pub contact_time: f64,
    /// Largest overlap (m).
    pub max_overlap: f64,
    /// Tangential restitution of the contact point: `v_t,cp' / v_t,cp` (−1 is a full
    /// reversal; NaN for a head-on impact).
    pub tangential_restitution: f64,
    /// Rebound tangential centre velocity of (the first) sphere (m/s).
    pub tangential_velocity: f64,
    /// Rebound angular velocity times radius of (the first) sphere (m/s), about the axis
    /// that tangential friction drives.
    pub spin_speed: f64,
    /// The time step used (s).
    pub dt: f64,
}

impl Impact {
    /// The seed's particle (4 mm, 2700 kg/m³), head-on at `speed`, 500 steps per
    /// (particle–particle) collision time, velocity Verlet. Contact onset and separation
    /// fall inside a step, a first-order error: with heavy damping (e = 0.05) the
    /// measured restitution is within 1 % of `e` only from about 400 steps per collision
    /// (see docs/dem-contact.md for the convergence table).
    #[must_use]
    pub fn new(law: ContactLaw, speed: f64) -> Self {
        Self {
            law,
            radius: 0.002,
            density: 2700.0,
            speed,
            angle_deg: 0.0,
            wall: false,
            steps_per_collision: 500.0,
            integrator: Integrator::VelocityVerlet,
        }
    }

    /// Runs the impact with no gravity until the bodies separate.
    pub fn run(&self) -> Result<ImpactReport, DemError> {
        let mut world = self.world()?;
        let dt = world.dt();
        let (vn0, slip0, _, _) = self.relative(&world);
        let mut max_overlap = 0.0f64;
        let mut prev = self.overlap(&world);
        let mut t_start = None;
        let t_limit = 100.0 * world.collision_time().max(dt);
        let mut t = 0.0;
        while t <= t_limit {
            world.step(Par::Seq)?;
            t += dt;
            let o = self.overlap(&world);
            // Contact starts and ends at the overlap's zero crossings, linearly
            // interpolated within the step.
            if t_start.is_none() && o > 0.0 {
                t_start = Some(t - dt * o / (o - prev).max(f64::MIN_POSITIVE));
            }
            max_overlap = max_overlap.max(o);
            if let (Some(t0), true) = (t_start, o <= 0.0) {
                let t_end = t - dt * o / (o - prev);
                let (vn1, slip1, vt1, spin1) = self.relative(&world);
                return Ok(ImpactReport {
                    restitution: -vn1 / vn0,
                    contact_time: t_end - t0,
                    max_overlap,
                    tangential_restitution: slip1 / slip0,
                    tangential_velocity: vt1,
                    spin_speed: spin1,
                    dt,
                });
            }
            prev = o;
        }
        Err(DemError::Parameter {
            field: "impact duration",
            value: t,
            allowed: "a collision that ends within 100 collision times",
        })
    }

    /// The world just before contact: body 1 (id 0) above body 2 or the wall at y = 0,
    /// approaching along −y, with the tangential component along x.
    fn world(&self) -> Result<World, DemError> {
        let r = self.radius;
        let th = self.angle_deg.to_radians();
        let (v_n, v_t) = (self.speed * th.cos(), self.speed * th.sin());
        let mut p = Particles::default();
        let walls = if self.wall {
            p.push([0.0, r * (1.0 + 1e-12), 0.0], r, self.density)?;
            vec![Wall::plane([0.0; 3], [0.0, 1.0, 0.0]).expect("unit normal")]
        } else {
            p.push([0.0, 2.0 * r * (1.0 + 1e-12), 0.0], r, self.density)?;
            p.push([0.0, 0.0, 0.0], r, self.density)?;
            Vec::new()
        };
        let settings = WorldSettings::new(self.law, Dimension::Spatial)
            .with_gravity([0.0; 3])
            .with_integrator(self.integrator);
        let mut world = World::try_new(p, walls, settings)?;
        let dt = world.suggested_dt(self.steps_per_collision);
        world.set_dt(dt)?;
        let i = first(&world);
        let scale = if self.wall { 1.0 } else { 0.5 };
        for (k, v) in world.velocities_mut().iter_mut().enumerate() {
            let sign = if k == i { 1.0 } else { -1.0 };
            *v = [sign * scale * v_t, -sign * scale * v_n, 0.0];
        }
        Ok(world)
    }

    /// Overlap of the bodies (m; negative apart).
    fn overlap(&self, w: &World) -> f64 {
        let (p, r) = (w.particles(), self.radius);
        if self.wall {
            r - p.pos[0][1]
        } else {
            let d: f64 = (0..3).map(|k| (p.pos[0][k] - p.pos[1][k]).powi(2)).sum();
            2.0 * r - d.sqrt()
        }
    }

    /// Body 1's relative normal (y) velocity, contact-point slip (x), tangential centre
    /// velocity and spin speed `R ω_z` (m/s).
    fn relative(&self, w: &World) -> (f64, f64, f64, f64) {
        let (p, r) = (w.particles(), self.radius);
        let i = first(w);
        let (v1, w1) = (p.vel[i], p.omega[i]);
        let (v2, w2) = if self.wall {
            ([0.0; 3], [0.0; 3])
        } else {
            (p.vel[1 - i], p.omega[1 - i])
        };
        // Contact point below body 1 (normal n = -y): slip_x = v_x + (ω × R n)_x
        // = v_x + R ω_z (for n = -y), body 2 touches from above.
        let slip = (v1[0] - v2[0]) + r * w1[2] + if self.wall { 0.0 } else { r * w2[2] };
        (v1[1] - v2[1], slip, v1[0], r * w1[2])
    }
}

/// The index of body 1 (id 0) in the world's order.
fn first(w: &World) -> usize {
    w.particles().id.iter().position(|&id| id == 0).unwrap_or(0)
}

/// Analytic linear spring–dashpot collision (`m* x'' + c x' + k x = 0`, `x(0) = 0`,
/// `x'(0) = v`): `(duration π/ω_d, maximum overlap)`, with `ω₀ = √(k/m*)`,
/// `ω_d = ω₀ √(1 − ζ²)`; the maximum is at `tan(ω_d t) = ω_d/(ζ ω₀)`.
#[must_use]
pub fn linear_analytic(k_n: f64, e: f64, m_eff: f64, v: f64) -> (f64, f64) {
    let zeta = dem_contact::damping_ratio(e);
    let w0 = (k_n / m_eff).sqrt();
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let t_max = if zeta > 0.0 {
        (wd / (zeta * w0)).atan() / wd
    } else {
        std::f64::consts::FRAC_PI_2 / wd
    };
    let x_max = v / wd * (-zeta * w0 * t_max).exp() * (wd * t_max).sin();
    (std::f64::consts::PI / wd, x_max)
}

/// Undamped Hertz collision: `(duration 2.868 (m*²/(R* E*² v))^(1/5), maximum overlap
/// (15 m* v² / (16 E* √R*))^(2/5))` (Johnson 1985, §11.4).
#[must_use]
pub fn hertz_analytic(e_star: f64, r_eff: f64, m_eff: f64, v: f64) -> (f64, f64) {
    let t = 2.868 * (m_eff * m_eff / (r_eff * e_star * e_star * v)).powf(0.2);
    let x = (15.0 * m_eff * v * v / (16.0 * e_star * r_eff.sqrt())).powf(0.4);
    (t, x)
}
