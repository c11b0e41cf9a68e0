//! The DEM world: particles, walls, a contact model, the neighbour list and the time
//! integrator.

// Per-particle loops index several parallel arrays with one index.
#![allow(clippy::needless_range_loop)]

use crate::kernel::{self, Block, Frame, Kick, Kin, Own, Private, Records, Shared, Window};
use crate::law::ContactModel;
use crate::neighbours::NeighbourList;
use crate::{ContactLaw, DemError, Par, Particles, Wall};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// Planar (pseudo-2D, motion in x–y, rotation about z) or full 3D.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Dimension {
    /// x–y motion only, rotation about z only; walls whose normal has a z component
    /// are inactive. For beds one particle thick, like the seed's.
    #[default]
    Planar,
    /// Full 3D, with front and back walls.
    Spatial,
}

/// Time integration of eqs. 1–2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Integrator {
    /// First-order Euler as DEM codes use it (the seed's §2.4): forces at `t_n`, then
    /// `v_{n+1} = v_n + a_n Δt`, `x_{n+1} = x_n + v_{n+1} Δt` (semi-implicit: the
    /// fully explicit update of `x` with `v_n` is unstable for an undamped spring).
    Euler,
    /// Second-order velocity Verlet: half kick, drift, forces, half kick. Dashpots and
    /// the tangential spring see the predicted end-of-step velocity
    /// `v_{n+1/2} + a_n Δt/2`, so that velocity-dependent forces are second-order too
    /// (LIGGGHTS's `nve/sphere` uses `v_{n+1/2}`, first order in the damping: 1.7 % off
    /// in `e` at e = 0.05 with 200 steps per collision).
    #[default]
    VelocityVerlet,
}

/// Settings of a [`World`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct WorldSettings {
    /// The contact law (particle–particle and particle–wall).
    pub law: ContactLaw,
    /// Planar or 3D.
    pub dimension: Dimension,
    /// Time integrator.
    pub integrator: Integrator,
    /// Gravity (m/s²).
    pub gravity: [f64; 3],
    /// Verlet skin as a fraction of the largest particle diameter (default 0.25, the
    /// LIGGGHTS peer's 1 mm for 4 mm spheres).
    pub skin_fraction: f64,
}

impl WorldSettings {
    /// Velocity Verlet, gravity 9.81 m/s² along −y, skin d/4.
    #[must_use]
    pub fn new(law: ContactLaw, dimension: Dimension) -> Self {
        Self {
            law,
            dimension,
            integrator: Integrator::VelocityVerlet,
            gravity: [0.0, -9.81, 0.0],
            skin_fraction: 0.25,
        }
    }

    /// The same settings with another integrator.
    #[must_use]
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }

    /// The same settings with another gravity vector.
    #[must_use]
    pub fn with_gravity(mut self, gravity: [f64; 3]) -> Self {
        self.gravity = gravity;
        self
    }
}

/// Particles, walls and contact model, advanced in time by [`World::step`].
#[derive(Debug, Clone)]
pub struct World {
    p: Particles,
    walls: Vec<Wall>,
    model: ContactModel,
    settings: WorldSettings,
    nl: NeighbourList,
    /// Tangential history of particle `i` on active wall `w` at `i * stride + w`, with
    /// `stride = max(n_walls, 1)`.
    wall_hist: Vec<[f64; 3]>,
    /// Walls within reach (radius + skin) of each particle at the last build, as bits.
    wall_mask: Vec<u64>,
    /// Packed contact state the force kernels read, one record per particle: planar
    /// `[x, y, v_x, v_y, ω_z, R]`, 3D `[x, y, z, v_x, v_y, v_z, ω_x, ω_y, ω_z, R]`.
    /// Velocities are the predicted end-of-step ones for velocity Verlet.
    kin2: Records<6>,
    kin3: Records<10>,
    /// The records a section writes for the next one (swapped in after it).
    kin2_next: Records<6>,
    kin3_next: Records<10>,
    /// Set when the caller changed velocities, so the packed state must be refilled.
    kin_stale: bool,
    /// Contact constants of each particle against a wall (`m* = m`, `R* = R`).
    wall_coef: Vec<[f64; 4]>,
    inv_mass: Vec<f64>,
    inv_inertia: Vec<f64>,
    /// Pair forces and `Σ n × F_t` summed per particle (see `kernel::forces`).
    sum_f: Vec<[f64; 3]>,
    sum_t: Vec<[f64; 3]>,
    /// The blocks of the last parallel section.
    part: Partition,
    /// Acceleration and angular acceleration at the last force evaluation (gravity and
    /// `f_ext` included); consumed before any reordering, so never permuted.
    accel: Vec<[f64; 3]>,
    alpha: Vec<[f64; 3]>,
    /// Set when the caller may have changed `f_ext` since `accel` was computed.
    accel_stale: bool,
    dt: f64,
    steps: u64,
    t_c: f64,
}

/// Everything of a [`World`] that changes as it steps — particles in the world's internal
/// order, neighbour list with contact history, wall histories, the accelerations velocity
/// Verlet carries between steps, the step count — so that
/// [`World::restore`] on a world built from the same particles, walls and settings
/// continues bit for bit as the original would have (checkpoint and restart). Opaque;
/// serialisable with the `serde` feature.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WorldState {
    p: Particles,
    nl: NeighbourList,
    wall_hist: Vec<[f64; 3]>,
    wall_mask: Vec<u64>,
    kin2: Vec<[f64; 6]>,
    kin3: Vec<[f64; 10]>,
    kin_stale: bool,
    wall_coef: Vec<[f64; 4]>,
    inv_mass: Vec<f64>,
    inv_inertia: Vec<f64>,
    accel: Vec<[f64; 3]>,
    alpha: Vec<[f64; 3]>,
    accel_stale: bool,
    dt: f64,
    steps: u64,
}

impl WorldState {
    /// The particles, in the world's internal order.
    #[must_use]
    pub fn particles(&self) -> &Particles {
        &self.p
    }
}

/// One section of parallel work (see [`Region`]).
#[derive(Debug, Clone, Copy)]
enum Phase {
    /// The opening kick and drift of velocity Verlet.
    Kick(Kick),
    /// Pair and wall forces, accelerations, the kick `h_close`, then the `next` drift;
    /// `store`: keep the contact forces and torques in the particles.
    Forces {
        h_close: f64,
        next: Option<Kick>,
        store: bool,
    },
}

impl Phase {
    /// Whether the section drifts the particles (and writes the next records).
    fn drifts(&self) -> bool {
        match self {
            Phase::Kick(_) => true,
            Phase::Forces { next, .. } => next.is_some(),
        }
    }

    fn run<const D3: bool>(self, fr: &Frame, b: &mut Block, kin: &mut impl Kin) -> (f64, usize) {
        match self {
            Phase::Kick(k) => kernel::kick::<D3>(fr, b, kin, k),
            Phase::Forces {
                h_close,
                next,
                store,
            } => {
                kernel::forces::<D3>(fr, b, kin);
                kernel::finish::<D3>(fr, b, kin, h_close, next, store)
            }
        }
    }

    /// Whether this section, if it drifts, ends a region: its drift met a non-finite
    /// state or needs a neighbour rebuild.
    fn stops(&self, (d2, bad): (f64, usize), half_skin2: f64) -> bool {
        self.drifts() && (bad != usize::MAX || d2 > half_skin2)
    }
}

/// The sections of a call.
#[derive(Debug, Clone, Copy)]
enum Plan {
    /// `n` steps. Velocity Verlet opens with a kick and drift, then has one forces
    /// section per step, each ending with the next step's kick and drift but the last;
    /// Euler has one forces section per step, each ending with its own kick and drift.
    Advance {
        verlet: bool,
        n: u64,
        h_close: f64,
        open: Kick,
    },
    /// Forces and accelerations at the current state.
    Forces,
}

impl Plan {
    fn sections(&self) -> u64 {
        match *self {
            Plan::Advance { verlet, n, .. } => n + u64::from(verlet),
            Plan::Forces => 1,
        }
    }

    /// Steps completed by the first `g` sections.
    fn steps_in(&self, g: u64) -> u64 {
        match *self {
            Plan::Advance { verlet: true, .. } => g.saturating_sub(1),
            Plan::Advance { .. } => g,
            Plan::Forces => 0,
        }
    }

    fn phase(&self, g: u64) -> Phase {
        match *self {
            Plan::Advance {
                verlet: true, open, ..
            } if g == 0 => Phase::Kick(open),
            Plan::Advance {
                verlet,
                n,
                h_close,
                open,
            } => {
                let last = if verlet { g == n } else { g + 1 == n };
                Phase::Forces {
                    h_close,
                    next: (!verlet || !last).then_some(open),
                    store: last,
                }
            }
            Plan::Forces => Phase::Forces {
                h_close: 0.0,
                next: None,
                store: true,
            },
        }
    }
}

/// A drift result of one block: largest squared displacement (as bits) and first
/// non-finite particle.
#[derive(Debug)]
struct Slot {
    max_d2: AtomicU64,
    bad: AtomicUsize,
}

/// One parallel region: consecutive sections of a [`Plan`], each split into the blocks
/// of the partition. The caller and a helper task per other thread of the pool run
/// [`Region::work`]: each claims the next (section, block) from one counter, waits until
/// the previous section is complete, and runs it. Whoever is there does the work, so a thread that comes late (asleep,
/// descheduled or busy elsewhere) delays nothing and nothing waits for a thread that
/// has not claimed work: no deadlock, whatever else runs on the pool. A section reads
/// one buffer of packed records and writes the other, which is why one section must be
/// complete before the next starts, and no more.
struct Region<'f, 'b> {
    frame: Frame<'f>,
    /// The records of even and odd sections.
    kins: [Shared<'f>; 2],
    blocks: Vec<Mutex<(Block<'b>, &'b mut Window)>>,
    plan: Plan,
    g0: u64,
    sections: usize,
    half_skin2: f64,
    claim: AtomicUsize,
    done: AtomicUsize,
    /// The first section not run (`usize::MAX` while none is known).
    stop_at: AtomicUsize,
    /// Set when a block panicked, so that nobody waits for it.
    abort: AtomicBool,
    /// Per section parity, per block.
    slots: [Vec<Slot>; 2],
}

/// Buffer `p` of two, and the other, mutable.
fn pair_of<T>(w: &mut [Vec<T>; 2], p: usize) -> (&[T], &mut [T]) {
    let [a, b] = w;
    if p == 0 { (a, b) } else { (b, a) }
}

/// Marks the region aborted if dropped while a block's work panics.
struct AbortOnUnwind<'a>(&'a AtomicBool);

impl Drop for AbortOnUnwind<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.store(true, Ordering::Release);
        }
    }
}

impl<'f, 'b> Region<'f, 'b> {
    fn new(
        frame: Frame<'f>,
        kins: [Shared<'f>; 2],
        blocks: Vec<Mutex<(Block<'b>, &'b mut Window)>>,
        plan: Plan,
        g0: u64,
        half_skin2: f64,
    ) -> Self {
        let slots = || {
            (0..blocks.len())
                .map(|_| Slot {
                    max_d2: AtomicU64::new(0),
                    bad: AtomicUsize::new(usize::MAX),
                })
                .collect()
        };
        Self {
            frame,
            kins,
            plan,
            g0,
            sections: (plan.sections() - g0) as usize,
            half_skin2,
            claim: AtomicUsize::new(0),
            done: AtomicUsize::new(0),
            stop_at: AtomicUsize::new(usize::MAX),
            abort: AtomicBool::new(false),
            slots: [slots(), slots()],
            blocks,
        }
    }

    fn work<const D3: bool>(&self) {
        let nb = self.blocks.len();
        loop {
            let c = self.claim.fetch_add(1, Ordering::Relaxed);
            let (s, t) = (c / nb, c % nb);
            if s >= self.sections {
                return;
            }
            if s > 0 {
                if !self.wait_done(s * nb) {
                    return;
                }
                if self.stops_after(s - 1) {
                    self.stop_at.store(s, Ordering::Relaxed);
                    return;
                }
            }
            let phase = self.plan.phase(self.g0 + s as u64);
            let (max_d2, bad) = {
                let _guard = AbortOnUnwind(&self.abort);
                let mut guard = self.blocks[t]
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                let (block, win) = &mut *guard;
                let shared = self.kins[s % 2];
                let own = block.base..block.base + block.pos.len();
                let p = s % 2;
                win.fill(p, &shared, own, s == 0);
                let (cur2, next2) = pair_of(&mut win.w2, p);
                let (cur3, next3) = pair_of(&mut win.w3, p);
                let mut kin = Private {
                    lo: win.lo,
                    export: win.export,
                    cur2,
                    cur3,
                    next2,
                    next3,
                    shared,
                };
                phase.run::<D3>(&self.frame, block, &mut kin)
            };
            let slot = &self.slots[s % 2][t];
            slot.max_d2.store(max_d2.to_bits(), Ordering::Relaxed);
            slot.bad.store(bad, Ordering::Relaxed);
            self.done.fetch_add(1, Ordering::Release);
        }
    }

    /// Waits until `target` blocks are done; false if the region was aborted.
    fn wait_done(&self, target: usize) -> bool {
        let mut spins = 0u32;
        while self.done.load(Ordering::Acquire) < target {
            if self.abort.load(Ordering::Acquire) {
                return false;
            }
            // Spin briefly (a section lasts tens of microseconds), then let others run.
            if spins < 256 {
                std::hint::spin_loop();
                spins += 1;
            } else {
                std::thread::yield_now();
            }
        }
        true
    }

    /// The drift result of complete section `s`, over its blocks.
    fn result(&self, s: usize) -> (f64, usize) {
        self.slots[s % 2]
            .iter()
            .fold((0.0f64, usize::MAX), |(d2, bad), x| {
                let d = f64::from_bits(x.max_d2.load(Ordering::Relaxed));
                (d2.max(d), bad.min(x.bad.load(Ordering::Relaxed)))
            })
    }

    /// Whether the region ends after complete section `s`: its drift met a non-finite
    /// state or needs a neighbour rebuild.
    fn stops_after(&self, s: usize) -> bool {
        let phase = self.plan.phase(self.g0 + s as u64);
        phase.stops(self.result(s), self.half_skin2)
    }

    /// Sections run and the last one's drift result, once every thread has returned.
    fn outcome(&self) -> (u64, (f64, usize)) {
        let ran = self.stop_at.load(Ordering::Relaxed).min(self.sections);
        (ran as u64, self.result(ran - 1))
    }
}

/// Particles split into contiguous blocks, one per thread (see the `kernel` module).
/// Derived from the neighbour list; not part of the state.
#[derive(Debug, Clone, Default)]
struct Partition {
    /// Threads and neighbour build it was made for (0 threads: none yet).
    threads: usize,
    builds: u64,
    /// Block `t` holds particles `bounds[t]..bounds[t + 1]`, pairs
    /// `pair_bounds[t]..pair_bounds[t + 1]` and incoming pairs
    /// `incoming[in_bounds[t]..in_bounds[t + 1]]`.
    bounds: Vec<usize>,
    pair_bounds: Vec<usize>,
    incoming: Vec<u32>,
    in_bounds: Vec<usize>,
    /// The incoming pairs' own copies of the tangential history.
    cross_hist: Vec<[f64; 3]>,
    /// Each block's private records (own particles and halo).
    windows: Vec<Window>,
}

impl Partition {
    /// `n` particles with `pairs` (sorted by first particle) into `threads` blocks,
    /// balanced by particles and pairs; each block's incoming pairs; and, for more than
    /// one block, each block's window of records and the part of it others read.
    fn build(&mut self, pairs: &[[u32; 2]], n: usize, threads: usize, d3: bool) {
        let first_pairs = |i: usize| pairs.partition_point(|p| (p[0] as usize) < i);
        // A particle's own work (walls, kicks, records) weighs 1.4 pairs: the balance
        // that measured fastest on two threads (0.6–2.0 tried).
        let work = |i: usize| 7 * i + 5 * first_pairs(i);
        let total = work(n);
        self.bounds.clear();
        self.bounds.push(0);
        for t in 1..threads {
            let target = total * t / threads;
            let lo = *self.bounds.last().unwrap_or(&0);
            let (mut a, mut b) = (lo, n);
            while a < b {
                let m = (a + b) / 2;
                if work(m) < target {
                    a = m + 1;
                } else {
                    b = m;
                }
            }
            self.bounds.push(a);
        }
        self.bounds.push(n);
        self.pair_bounds.clear();
        self.pair_bounds
            .extend(self.bounds.iter().map(|&b| first_pairs(b)));
        // Pairs reaching into a later block, listed under that block in pair order.
        let bounds = &self.bounds;
        let block_of = |i: u32| bounds[1..].partition_point(|&b| b <= i as usize);
        let mut reach: Vec<(usize, u32)> = pairs
            .iter()
            .enumerate()
            .filter_map(|(k, &[i, j])| {
                let bj = block_of(j);
                (bj != block_of(i)).then_some((bj, k as u32))
            })
            .collect();
        reach.sort_by_key(|&(b, _)| b);
        self.incoming.clear();
        self.incoming.extend(reach.iter().map(|&(_, k)| k));
        self.in_bounds.clear();
        self.in_bounds
            .extend((0..=threads).map(|t| reach.partition_point(|&(b, _)| b < t)));
        self.windows.clear();
        if threads > 1 {
            self.build_windows(pairs, d3);
        }
        self.threads = threads;
    }

    /// Each block reads its own particles, the first particles of its incoming pairs and
    /// the second particles of its own pairs; it exports those of its own particles
    /// that lie in other blocks' windows.
    fn build_windows(&mut self, pairs: &[[u32; 2]], d3: bool) {
        let threads = self.bounds.len() - 1;
        for t in 0..threads {
            let (a, b) = (self.bounds[t], self.bounds[t + 1]);
            let inc = &self.incoming[self.in_bounds[t]..self.in_bounds[t + 1]];
            let own = &pairs[self.pair_bounds[t]..self.pair_bounds[t + 1]];
            let lo = inc
                .iter()
                .map(|&k| pairs[k as usize][0] as usize)
                .fold(a, usize::min);
            let hi = own.iter().map(|p| p[1] as usize + 1).fold(b, usize::max);
            let (len2, len3) = if d3 { (0, hi - lo) } else { (hi - lo, 0) };
            let buf2 = || vec![[0.0; 6]; len2];
            let buf3 = || vec![[0.0; 10]; len3];
            self.windows.push(Window {
                lo,
                hi,
                export: (a, b),
                w2: [buf2(), buf2()],
                w3: [buf3(), buf3()],
            });
        }
        for t in 0..threads {
            let (a, b) = (self.bounds[t], self.bounds[t + 1]);
            let w = &self.windows;
            let below = w[..t].iter().map(|w| w.hi).fold(a, usize::max).min(b);
            let above = w[t + 1..].iter().map(|w| w.lo).fold(b, usize::min).max(a);
            self.windows[t].export = (below, above);
        }
    }
}

/// The two buffers of packed records, current and next at a region's start.
struct Buffers<'a> {
    k2: &'a mut Records<6>,
    k2n: &'a mut Records<6>,
    k3: &'a mut Records<10>,
    k3n: &'a mut Records<10>,
}

impl<'a> Buffers<'a> {
    /// Exclusive access for a section of parity `p` (0: reads the current buffer).
    fn own(&mut self, p: u64) -> Own<'_> {
        let (a2, b2) = (self.k2.as_mut_slice(), self.k2n.as_mut_slice());
        let (a3, b3) = (self.k3.as_mut_slice(), self.k3n.as_mut_slice());
        if p % 2 == 0 {
            Own {
                cur2: a2,
                cur3: a3,
                next2: b2,
                next3: b3,
            }
        } else {
            Own {
                cur2: b2,
                cur3: b3,
                next2: a2,
                next3: a3,
            }
        }
    }

    /// Shared access for even and odd sections.
    fn shared(self) -> [Shared<'a>; 2] {
        let (a2, b2) = (self.k2.as_slice(), self.k2n.as_slice());
        let (a3, b3) = (self.k3.as_slice(), self.k3n.as_slice());
        [
            Shared {
                cur2: a2,
                cur3: a3,
                next2: b2,
                next3: b3,
            },
            Shared {
                cur2: b2,
                cur3: b3,
                next2: a2,
                next3: a3,
            },
        ]
    }
}

/// The sections `g0..` of a plan, and the rebuild threshold that may end them early.
#[derive(Clone, Copy)]
struct Span {
    plan: Plan,
    g0: u64,
    half_skin2: f64,
}

/// Where the whole block is cut into the partition's blocks.
struct Cuts<'a> {
    bounds: &'a [usize],
    pair_bounds: &'a [usize],
    in_bounds: &'a [usize],
    stride: usize,
}

/// A region on the calling thread alone: one block, plain loads and stores.
#[inline(always)]
fn run_alone<const D3: bool>(
    fr: &Frame,
    mut whole: Block,
    mut bufs: Buffers,
    span: Span,
) -> (u64, (f64, usize)) {
    let sections = span.plan.sections() - span.g0;
    let (mut ran, mut last) = (0, (0.0, usize::MAX));
    while ran < sections {
        let phase = span.plan.phase(span.g0 + ran);
        last = phase.run::<D3>(fr, &mut whole, &mut bufs.own(ran));
        ran += 1;
        if phase.stops(last, span.half_skin2) {
            break;
        }
    }
    (ran, last)
}

/// A region on the threads of the current rayon pool (see [`Region`]).
fn run_shared<const D3: bool>(
    fr: Frame,
    whole: Block,
    windows: &mut [Window],
    cuts: Cuts,
    kins: [Shared; 2],
    span: Span,
) -> (u64, (f64, usize)) {
    let threads = cuts.bounds.len() - 1;
    let mut blocks = Vec::with_capacity(threads);
    let mut rest = whole;
    let mut windows = windows.iter_mut();
    for t in 0..threads {
        let (head, tail) = rest.split(
            cuts.bounds[t + 1] - cuts.bounds[t],
            cuts.pair_bounds[t + 1] - cuts.pair_bounds[t],
            cuts.in_bounds[t + 1] - cuts.in_bounds[t],
            cuts.stride,
        );
        blocks.push(Mutex::new((
            head,
            windows.next().expect("a window per block"),
        )));
        rest = tail;
    }
    let region = Region::new(fr, kins, blocks, span.plan, span.g0, span.half_skin2);
    // Helpers for the other threads, the caller working at once: a helper that starts
    // after the region is over returns at once, and one never taken is run (and
    // returns) by the caller at the scope's end, so nobody waits for a sleeping worker
    // to wake (a broadcast would, once per call).
    rayon::in_place_scope(|scope| {
        for _ in 1..threads {
            scope.spawn(|_| region.work::<D3>());
        }
        region.work::<D3>();
    });
    region.outcome()
}

/// Walls are tracked per particle in a 64-bit mask.
const MAX_WALLS: usize = 64;

impl World {
    /// Checks the settings and particles (none may start more than 10 % of its radius
    /// inside a wall), builds the
    /// neighbour list and computes the initial forces. The time step starts at
    /// [`World::suggested_dt`]`(20)`.
    pub fn try_new(
        p: Particles,
        walls: Vec<Wall>,
        settings: WorldSettings,
    ) -> Result<Self, DemError> {
        let model = settings.law.prepare()?;
        let sf = settings.skin_fraction;
        if !(sf.is_finite() && sf > 0.0 && sf <= 2.0) {
            return Err(DemError::Parameter {
                field: "skin_fraction",
                value: sf,
                allowed: "(0, 2] particle diameters",
            });
        }
        for (k, g) in settings.gravity.iter().enumerate() {
            if !g.is_finite() {
                return Err(DemError::Parameter {
                    field: ["gravity.x", "gravity.y", "gravity.z"][k],
                    value: *g,
                    allowed: "finite",
                });
            }
        }
        let planar = settings.dimension == Dimension::Planar;
        let walls: Vec<Wall> = walls
            .into_iter()
            .filter(|w| !planar || w.is_in_plane())
            .collect();
        if walls.len() > MAX_WALLS {
            return Err(DemError::Parameter {
                field: "walls",
                value: walls.len() as f64,
                allowed: "at most 64 active walls",
            });
        }
        // A packed bed rests on its walls with small contact overlaps (~0.03 % of R under
        // the seed's bed weight); more than 10 % of R is a particle placed inside.
        for i in 0..p.len() {
            for (wi, w) in walls.iter().enumerate() {
                let overlap = p.radius[i] - w.distance(p.pos[i]);
                if overlap > 0.1 * p.radius[i] {
                    return Err(DemError::InsideWall {
                        index: i,
                        pos: p.pos[i],
                        radius: p.radius[i],
                        wall: wi,
                        overlap,
                    });
                }
            }
        }
        let r_max = p.radius.iter().copied().fold(0.0, f64::max);
        let t_c = shortest_collision_time(&model, &p);
        let mut world = Self {
            wall_hist: vec![[0.0; 3]; p.len() * walls.len().max(1)],
            wall_mask: Vec::new(),
            p,
            walls,
            model,
            settings,
            nl: NeighbourList::new(sf * 2.0 * r_max),
            kin2: Records::default(),
            kin3: Records::default(),
            kin2_next: Records::default(),
            kin3_next: Records::default(),
            kin_stale: true,
            wall_coef: Vec::new(),
            inv_mass: Vec::new(),
            inv_inertia: Vec::new(),
            sum_f: Vec::new(),
            sum_t: Vec::new(),
            part: Partition::default(),
            accel: Vec::new(),
            alpha: Vec::new(),
            accel_stale: true,
            dt: 0.0,
            steps: 0,
            t_c,
        };
        world.dt = world.suggested_dt(20.0);
        world.fill_kin();
        world.rebuild();
        world.compute_forces(Par::Seq);
        Ok(world)
    }

    /// A copy of the changing state, for a checkpoint.
    #[must_use]
    pub fn state(&self) -> WorldState {
        WorldState {
            p: self.p.clone(),
            nl: self.nl.clone(),
            wall_hist: self.wall_hist.clone(),
            wall_mask: self.wall_mask.clone(),
            kin2: self.kin2.to_vec(),
            kin3: self.kin3.to_vec(),
            kin_stale: self.kin_stale,
            wall_coef: self.wall_coef.clone(),
            inv_mass: self.inv_mass.clone(),
            inv_inertia: self.inv_inertia.clone(),
            accel: self.accel.clone(),
            alpha: self.alpha.clone(),
            accel_stale: self.accel_stale,
            dt: self.dt,
            steps: self.steps,
        }
    }

    /// Continues from `state`, taken by [`World::state`] of a world with the same
    /// walls and settings. Refuses a state of another particle count or wall count, or
    /// whose time step breaks this world's limit.
    pub fn restore(&mut self, state: WorldState) -> Result<(), DemError> {
        let stride = self.walls.len().max(1);
        if state.p.len() != self.p.len() || state.wall_hist.len() != state.p.len() * stride {
            return Err(DemError::Parameter {
                field: "state",
                value: state.p.len() as f64,
                allowed: "a state of a world with the same particles and walls",
            });
        }
        if !(state.dt > 0.0 && state.dt <= self.max_dt()) {
            return Err(DemError::TimeStep {
                dt: state.dt,
                limit: self.max_dt(),
                t_c: self.t_c,
            });
        }
        let WorldState {
            p,
            nl,
            wall_hist,
            wall_mask,
            kin2,
            kin3,
            kin_stale,
            wall_coef,
            inv_mass,
            inv_inertia,
            accel,
            alpha,
            accel_stale,
            dt,
            steps,
        } = state;
        self.p = p;
        self.nl = nl;
        self.wall_hist = wall_hist;
        self.wall_mask = wall_mask;
        self.kin2 = kin2.into();
        self.kin3 = kin3.into();
        self.kin_stale = kin_stale;
        self.wall_coef = wall_coef;
        self.inv_mass = inv_mass;
        self.inv_inertia = inv_inertia;
        self.accel = accel;
        self.alpha = alpha;
        self.accel_stale = accel_stale;
        self.dt = dt;
        self.steps = steps;
        self.part = Partition::default();
        Ok(())
    }

    /// The particles (in the world's current order; see [`Particles::id`]).
    #[must_use]
    pub fn particles(&self) -> &Particles {
        &self.p
    }

    /// Mutable access to the external forces `f_ext` (N), e.g. to set the gas drag
    /// before a series of sub-steps. Indexed like [`World::particles`].
    pub fn external_forces_mut(&mut self) -> &mut [[f64; 3]] {
        self.accel_stale = true;
        &mut self.p.f_ext
    }

    /// Velocities, for a caller that changes them (e.g. to set an initial state).
    /// Indexed like [`World::particles`].
    pub fn velocities_mut(&mut self) -> &mut [[f64; 3]] {
        self.kin_stale = true;
        &mut self.p.vel
    }

    /// Angular velocities. Indexed like [`World::particles`].
    pub fn angular_velocities_mut(&mut self) -> &mut [[f64; 3]] {
        self.kin_stale = true;
        &mut self.p.omega
    }

    /// The walls that act (in planar mode, only those with in-plane normals).
    #[must_use]
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The prepared contact model.
    #[must_use]
    pub fn model(&self) -> &ContactModel {
        &self.model
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &WorldSettings {
        &self.settings
    }

    /// Shortest binary collision time over the particle sizes present and walls (s):
    /// the linear law's damped half period, or the Hertz duration at 10 m/s impact.
    #[must_use]
    pub fn collision_time(&self) -> f64 {
        self.t_c
    }

    /// `t_c / n`: the collision resolved in `n` steps (20 or more is usual).
    #[must_use]
    pub fn suggested_dt(&self, n: f64) -> f64 {
        self.t_c / n
    }

    /// The largest accepted time step, `t_c / 5`: below the velocity Verlet stability
    /// bound `2/ω` for the stiffest mode of a dense packing, about 2.5 times the binary
    /// contact frequency.
    #[must_use]
    pub fn max_dt(&self) -> f64 {
        self.t_c / 5.0
    }

    /// Sets the time step, refusing one above [`World::max_dt`].
    pub fn set_dt(&mut self, dt: f64) -> Result<(), DemError> {
        if !(dt.is_finite() && dt > 0.0 && dt <= self.max_dt()) {
            return Err(DemError::TimeStep {
                dt,
                limit: self.max_dt(),
                t_c: self.t_c,
            });
        }
        self.dt = dt;
        Ok(())
    }

    /// The time step (s).
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Neighbour-list builds so far.
    #[must_use]
    pub fn neighbour_builds(&self) -> u64 {
        self.nl.builds
    }

    /// Number of pairs in the neighbour list.
    #[must_use]
    pub fn neighbour_pairs(&self) -> usize {
        self.nl.pairs.len()
    }

    /// Elastic energy stored in the normal springs of all contacts, walls included (J).
    /// (Tangential springs: [`tangential_energy`](Self::tangential_energy).)
    #[must_use]
    pub fn elastic_energy(&self) -> f64 {
        let p = &self.p;
        let mut e = 0.0;
        for &[i, j] in &self.nl.pairs {
            let (i, j) = (i as usize, j as usize);
            let delta = self.pair_overlap(i, j);
            if delta > 0.0 {
                let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
                e += self.model.normal_energy(delta, r_eff);
            }
        }
        for i in 0..p.len() {
            for w in &self.walls {
                let delta = p.radius[i] - w.distance(p.pos[i]);
                if delta > 0.0 {
                    e += self.model.normal_energy(delta, p.radius[i]);
                }
            }
        }
        e
    }

    /// Overlap `R_i + R_j − |x_j − x_i|` of particles `i` and `j` (m; negative apart),
    /// in the plane for planar mode.
    fn pair_overlap(&self, i: usize, j: usize) -> f64 {
        let p = &self.p;
        let dk = if self.settings.dimension == Dimension::Spatial {
            3
        } else {
            2
        };
        let mut d2 = 0.0;
        for k in 0..dk {
            let d = p.pos[j][k] - p.pos[i][k];
            d2 += d * d;
        }
        p.radius[i] + p.radius[j] - d2.sqrt()
    }

    /// Elastic energy stored in the tangential springs of all contacts, walls included
    /// (J): `k_t |s|²/2` with `s` the contact's tangential history and `k_t` its
    /// stiffness at the current overlap (Hertz–Mindlin: `k_t0 √δ`). With friction, a
    /// contact's sliding is bounded by this store, so the mechanical energy that can
    /// only decrease is kinetic + [`elastic_energy`](Self::elastic_energy) + this.
    #[must_use]
    pub fn tangential_energy(&self) -> f64 {
        let p = &self.p;
        let spring = |coef: &[f64; 4], delta: f64, h: &[f64; 3]| {
            let k_t = self.model.respond(coef, delta, 0.0).k_t;
            0.5 * k_t * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
        };
        let mut e = 0.0;
        for ((&[i, j], coef), h) in self.nl.pairs.iter().zip(&self.nl.coef).zip(&self.nl.hist) {
            let delta = self.pair_overlap(i as usize, j as usize);
            if delta > 0.0 {
                e += spring(coef, delta, h);
            }
        }
        let stride = self.walls.len().max(1);
        for i in 0..p.len() {
            for (wi, w) in self.walls.iter().enumerate() {
                let delta = p.radius[i] - w.distance(p.pos[i]);
                if delta > 0.0 {
                    e += spring(&self.wall_coef[i], delta, &self.wall_hist[i * stride + wi]);
                }
            }
        }
        e
    }

    /// Gravitational potential energy relative to the origin (J).
    #[must_use]
    pub fn potential_energy(&self) -> f64 {
        let g = self.settings.gravity;
        (0..self.p.len())
            .map(|i| {
                let x = self.p.pos[i];
                -self.p.mass[i] * (g[0] * x[0] + g[1] * x[1] + g[2] * x[2])
            })
            .sum()
    }

    /// Advances one time step: [`World::advance`]`(1, par)`.
    pub fn step(&mut self, par: Par) -> Result<(), DemError> {
        self.advance(1, par)
    }

    /// Advances `n` time steps with `f_ext` held, bit-identical to `n` calls of
    /// [`World::step`] but faster: between steps inside the call, the closing half kick
    /// of one step, the next step's opening kick and drift and the packing of the next
    /// contact records are one pass over the particles, so that a step is one parallel
    /// section (pairs, walls, kicks) instead of two. Stops with
    /// [`DemError::NonFinite`] (state left as it was computed, for inspection) if a
    /// velocity or position turns non-finite.
    pub fn advance(&mut self, n: u64, par: Par) -> Result<(), DemError> {
        if n == 0 {
            return Ok(());
        }
        if self.kin_stale {
            self.fill_kin();
        }
        if self.accel_stale {
            self.refresh_accel();
        }
        match self.settings.dimension {
            Dimension::Planar => self.advance_dim::<false>(n, par),
            Dimension::Spatial => self.advance_dim::<true>(n, par),
        }
    }

    fn advance_dim<const D3: bool>(&mut self, n: u64, par: Par) -> Result<(), DemError> {
        let dt = self.dt;
        let verlet = self.settings.integrator == Integrator::VelocityVerlet;
        // Velocity Verlet: kick Δt/2, drift Δt, forces, kick Δt/2. Euler (§2.4):
        // forces, then v += a Δt and x += v Δt.
        let open = Kick {
            h_v: if verlet { 0.5 * dt } else { dt },
            h_x: dt,
            h_pred: if verlet { 0.5 * dt } else { 0.0 },
        };
        let plan = Plan::Advance {
            verlet,
            n,
            h_close: if verlet { 0.5 * dt } else { 0.0 },
            open,
        };
        let steps0 = self.steps;
        let mut g = 0;
        while g < plan.sections() {
            let (ran, last) = self.region::<D3>(par, plan, g);
            g += ran;
            self.steps = steps0 + plan.steps_in(g);
            if plan.phase(g - 1).drifts() {
                // The drift of section g − 1 belongs to step g of this call.
                self.after_drift(last, steps0 + g)?;
            }
        }
        Ok(())
    }

    /// After a drift: stops if a state is not finite, and rebuilds the neighbour list if
    /// some particle has moved more than half the skin since the last build.
    fn after_drift(&mut self, (max_d2, bad): (f64, usize), step: u64) -> Result<(), DemError> {
        if bad != usize::MAX {
            return Err(self.non_finite(bad, step));
        }
        if max_d2 > 0.25 * self.nl.skin * self.nl.skin {
            self.rebuild();
        }
        Ok(())
    }
    fn non_finite(&self, i: usize, step: u64) -> DemError {
        // Report by position, the state as it is now.
        let i = (0..self.p.len())
            .find(|&k| {
                !self.p.pos[k]
                    .iter()
                    .chain(&self.p.vel[k])
                    .all(|c| c.is_finite())
            })
            .unwrap_or(i.min(self.p.len().saturating_sub(1)));
        let what = if self.p.pos[i].iter().all(|c| c.is_finite()) {
            "velocity"
        } else {
            "position"
        };
        DemError::NonFinite {
            index: i,
            id: self.p.id[i],
            what,
            step,
        }
    }

    /// Fills the packed contact state from the particles' current state.
    fn fill_kin(&mut self) {
        let p = &self.p;
        let n = p.len();
        if self.settings.dimension == Dimension::Spatial {
            let rec = |i: usize| {
                let (x, v, w) = (p.pos[i], p.vel[i], p.omega[i]);
                let r = p.radius[i];
                [x[0], x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2], r]
            };
            self.kin3 = (0..n).map(rec).collect::<Vec<_>>().into();
        } else {
            let rec = |i: usize| {
                let (x, v, w) = (p.pos[i], p.vel[i], p.omega[i]);
                [x[0], x[1], v[0], v[1], w[2], p.radius[i]]
            };
            self.kin2 = (0..n).map(rec).collect::<Vec<_>>().into();
        }
        self.kin_stale = false;
    }

    /// Recomputes the accelerations from the stored contact forces, after the caller
    /// changed `f_ext`.
    fn refresh_accel(&mut self) {
        let g = self.settings.gravity;
        let p = &self.p;
        let n = p.len();
        self.accel.resize(n, [0.0; 3]);
        self.alpha.resize(n, [0.0; 3]);
        for i in 0..n {
            for k in 0..3 {
                self.accel[i][k] = (p.f_contact[i][k] + p.f_ext[i][k]) * self.inv_mass[i] + g[k];
                self.alpha[i][k] = p.torque[i][k] * self.inv_inertia[i];
            }
        }
        self.accel_stale = false;
    }

    fn rebuild(&mut self) {
        let n_w = self.walls.len().max(1);
        let (wall_hist, k2, k3) = (&mut self.wall_hist, &mut self.kin2, &mut self.kin3);
        let d3 = self.settings.dimension == Dimension::Spatial;
        let permute = |order: &[u32]| {
            let old = std::mem::take(wall_hist);
            wall_hist.reserve(old.len());
            for &o in order {
                let o = o as usize;
                wall_hist.extend_from_slice(&old[o * n_w..(o + 1) * n_w]);
            }
            if d3 {
                k3.permute(order);
            } else {
                k2.permute(order);
            }
        };
        if d3 {
            self.nl.rebuild::<true>(&mut self.p, permute);
        } else {
            self.nl.rebuild::<false>(&mut self.p, permute);
        }
        // Per-pair and per-particle constants, in the new order.
        let p = &self.p;
        let model = self.model;
        self.nl.coef.clear();
        self.nl.coef.extend(self.nl.pairs.iter().map(|&[i, j]| {
            let (i, j) = (i as usize, j as usize);
            let m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
            let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
            model.pair_coefficients(m_eff, r_eff)
        }));
        self.wall_coef.clear();
        self.wall_coef
            .extend((0..p.len()).map(|i| model.pair_coefficients(p.mass[i], p.radius[i])));
        self.inv_mass.clear();
        self.inv_mass.extend(p.mass.iter().map(|m| 1.0 / m));
        self.inv_inertia.clear();
        self.inv_inertia
            .extend((0..p.len()).map(|i| 1.0 / p.inertia(i)));
        // A particle moves less than half the skin before the next build, so a wall
        // farther than R + skin now cannot be touched before then.
        let skin = self.nl.skin;
        self.wall_mask.clear();
        self.wall_mask.extend((0..p.len()).map(|i| {
            self.walls
                .iter()
                .enumerate()
                .filter(|(_, w)| w.distance(p.pos[i]) < p.radius[i] + skin)
                .fold(0u64, |m, (wi, _)| m | (1u64 << wi))
        }));
    }

    /// Computes contact forces and torques at the current state (no integration).
    pub fn compute_forces(&mut self, par: Par) {
        if self.kin_stale {
            self.fill_kin();
        }
        match self.settings.dimension {
            Dimension::Planar => self.region::<false>(par, Plan::Forces, 0),
            Dimension::Spatial => self.region::<true>(par, Plan::Forces, 0),
        };
    }

    /// Blocks of particles for `threads` threads (see [`Partition::build`]), made anew
    /// after a neighbour build or a change of thread count, with fresh copies of the
    /// incoming pairs' history.
    fn partition(&mut self, threads: usize) {
        let part = &mut self.part;
        if part.threads != threads || part.builds != self.nl.builds {
            let d3 = self.settings.dimension == Dimension::Spatial;
            part.build(&self.nl.pairs, self.p.len(), threads, d3);
            part.builds = self.nl.builds;
        }
        part.cross_hist.clear();
        part.cross_hist
            .extend(part.incoming.iter().map(|&k| self.nl.hist[k as usize]));
    }

    /// Runs the sections `g0..` of `plan` as one parallel region over the current
    /// rayon pool (the calling thread alone for [`Par::Seq`]), until the plan ends or a
    /// drift needs a neighbour rebuild or met a non-finite state. Returns how many
    /// sections ran and the last one's drift result (see [`kernel::finish`]).
    fn region<const D3: bool>(&mut self, par: Par, plan: Plan, g0: u64) -> (u64, (f64, usize)) {
        let threads = match par {
            Par::Seq => 1,
            Par::Rayon => rayon::current_num_threads().max(1),
        };
        self.partition(threads);
        self.size_buffers::<D3>();
        let stride = self.walls.len().max(1);
        let Particles {
            pos,
            vel,
            omega,
            radius,
            f_ext,
            f_contact,
            torque,
            ..
        } = &mut self.p;
        let fr = Frame {
            pairs: &self.nl.pairs,
            coef: &self.nl.coef,
            model: self.model,
            dt: self.dt,
            gravity: self.settings.gravity,
            walls: &self.walls,
            wall_coef: &self.wall_coef,
            wall_mask: &self.wall_mask,
            inv_mass: &self.inv_mass,
            inv_inertia: &self.inv_inertia,
            f_ext,
            radius,
            at_build: &self.nl.pos_at_build,
        };
        let part = &mut self.part;
        let whole = Block {
            base: 0,
            pair_base: 0,
            incoming: &part.incoming,
            cross_hist: &mut part.cross_hist,
            hist: &mut self.nl.hist,
            pos,
            vel,
            omega,
            f_contact,
            torque,
            accel: &mut self.accel,
            alpha: &mut self.alpha,
            sum_f: &mut self.sum_f,
            sum_t: if D3 { &mut self.sum_t } else { &mut [] },
            wall_hist: &mut self.wall_hist,
        };
        let bufs = Buffers {
            k2: &mut self.kin2,
            k2n: &mut self.kin2_next,
            k3: &mut self.kin3,
            k3n: &mut self.kin3_next,
        };
        let span = Span {
            plan,
            g0,
            half_skin2: 0.25 * self.nl.skin.powi(2),
        };
        let (ran, last) = if threads == 1 {
            run_alone::<D3>(&fr, whole, bufs, span)
        } else {
            let cuts = Cuts {
                bounds: &part.bounds,
                pair_bounds: &part.pair_bounds,
                in_bounds: &part.in_bounds,
                stride,
            };
            run_shared::<D3>(fr, whole, &mut part.windows, cuts, bufs.shared(), span)
        };
        self.close_region(plan, g0, ran, threads);
        (ran, last)
    }

    /// Buffers a region writes, at the particle count.
    fn size_buffers<const D3: bool>(&mut self) {
        let n = self.p.len();
        self.accel.resize(n, [0.0; 3]);
        self.alpha.resize(n, [0.0; 3]);
        // The pair sums start clean: `finish` zeroes what it reads.
        if self.sum_f.len() != n {
            self.sum_f.clear();
            self.sum_f.resize(n, [0.0; 3]);
        }
        if D3 && self.sum_t.len() != n {
            self.sum_t.clear();
            self.sum_t.resize(n, [0.0; 3]);
        }
        if D3 {
            self.kin3_next.resize(n);
        } else {
            self.kin2_next.resize(n);
        }
    }

    /// After `ran` sections from `g0`: the current records in `kin2`/`kin3`, complete.
    fn close_region(&mut self, plan: Plan, g0: u64, ran: u64, threads: usize) {
        let drifts = (g0..g0 + ran).filter(|&g| plan.phase(g).drifts()).count();
        if drifts % 2 == 1 {
            std::mem::swap(&mut self.kin2, &mut self.kin2_next);
            std::mem::swap(&mut self.kin3, &mut self.kin3_next);
        }
        if threads > 1 && drifts > 0 {
            // The shared buffer got only the records other blocks read.
            let part = &mut self.part;
            for (t, w) in part.windows.iter_mut().enumerate() {
                let own = part.bounds[t]..part.bounds[t + 1];
                w.publish(drifts % 2, own, &mut self.kin2, &mut self.kin3);
            }
        }
        if (g0..g0 + ran).any(|g| matches!(plan.phase(g), Phase::Forces { .. })) {
            self.accel_stale = false;
        }
    }
}

/// Shortest binary collision time among the particle sizes present (pairs of the
/// lightest particle with itself, and with a wall).
fn shortest_collision_time(model: &ContactModel, p: &Particles) -> f64 {
    if p.is_empty() {
        return f64::INFINITY;
    }
    let i = (0..p.len())
        .min_by(|&a, &b| p.mass[a].total_cmp(&p.mass[b]))
        .unwrap_or(0);
    let (m, r) = (p.mass[i], p.radius[i]);
    model
        .collision_time(0.5 * m, 0.5 * r, 10.0)
        .min(model.collision_time(m, r, 10.0))
}
