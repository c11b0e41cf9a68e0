//! The sections of a call (kick, forces) and how they run: on the calling thread alone,
//! or as one parallel region whose blocks the threads of the pool claim and run in
//! section order.

use super::World;
use crate::kernel::{
    self, Block, DriftCheck, Frame, Kick, Kin, Own, Private, Records, Shared, Window,
};
use crate::slot::{planar, spatial};
use crate::{Par, Particles};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// One section of parallel work (see [`Region`]).
#[derive(Debug, Clone, Copy)]
pub(super) enum Phase {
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
    pub(super) fn drifts(&self) -> bool {
        match self {
            Phase::Kick(_) => true,
            Phase::Forces { next, .. } => next.is_some(),
        }
    }

    fn run<const D3: bool>(self, fr: &Frame, b: &mut Block, kin: &mut impl Kin) -> DriftCheck {
        // The law's terms are chosen once per world and compiled into the kernels: only
        // the combinations `ContactTerms::needed` can give (3D always has the
        // tangential terms). A world with species reads each contact's friction from
        // its own array (`MIX`); without the tangential terms friction is not read, and
        // every other constant is per contact in either world.
        let (dash, mix) = (fr.terms.dashpot, fr.mixed && fr.terms.tangential);
        match (D3, fr.terms.tangential, dash, mix) {
            (true, _, true, false) => self.run_terms::<true, true, true, false>(fr, b, kin),
            (true, _, true, true) => self.run_terms::<true, true, true, true>(fr, b, kin),
            (true, _, false, false) => self.run_terms::<true, true, false, false>(fr, b, kin),
            (true, _, false, true) => self.run_terms::<true, true, false, true>(fr, b, kin),
            (false, true, true, false) => self.run_terms::<false, true, true, false>(fr, b, kin),
            (false, true, true, true) => self.run_terms::<false, true, true, true>(fr, b, kin),
            (false, true, false, false) => self.run_terms::<false, true, false, false>(fr, b, kin),
            (false, true, false, true) => self.run_terms::<false, true, false, true>(fr, b, kin),
            (false, false, true, _) => self.run_terms::<false, false, true, false>(fr, b, kin),
            (false, false, false, _) => self.run_terms::<false, false, false, false>(fr, b, kin),
        }
    }

    /// [`Phase::run`] with the law's terms (and whether friction is per contact)
    /// compile-time constants.
    fn run_terms<const D3: bool, const TAN: bool, const DASH: bool, const MIX: bool>(
        self,
        fr: &Frame,
        b: &mut Block,
        kin: &mut impl Kin,
    ) -> DriftCheck {
        match self {
            Phase::Kick(k) => kernel::kick::<D3>(fr, b, kin, k),
            Phase::Forces {
                h_close,
                next,
                store,
            } => {
                kernel::forces::<D3, TAN, DASH, MIX>(fr, b, kin);
                kernel::finish::<D3, TAN, DASH, MIX>(fr, b, kin, h_close, next, store)
            }
        }
    }

    /// Whether this section, if it drifts, ends a region: its drift met a non-finite
    /// state or needs a neighbour rebuild.
    fn stops(&self, check: DriftCheck, half_skin2: f64) -> bool {
        self.drifts() && check.stops(half_skin2)
    }
}

/// The sections of a call.
#[derive(Debug, Clone, Copy)]
pub(super) enum Plan {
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
    pub(super) fn sections(&self) -> u64 {
        match *self {
            Plan::Advance { verlet, n, .. } => n + u64::from(verlet),
            Plan::Forces => 1,
        }
    }

    /// Steps completed by the first `g` sections.
    pub(super) fn steps_in(&self, g: u64) -> u64 {
        match *self {
            Plan::Advance { verlet: true, .. } => g.saturating_sub(1),
            Plan::Advance { .. } => g,
            Plan::Forces => 0,
        }
    }

    pub(super) fn phase(&self, g: u64) -> Phase {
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

/// The [`DriftCheck`] of one block, readable by every thread: the largest squared
/// displacement as bits, and the first non-finite particle (`usize::MAX`: none).
#[derive(Debug)]
struct Slot {
    max_disp2: AtomicU64,
    non_finite: AtomicUsize,
}

impl Slot {
    fn new() -> Self {
        Slot {
            max_disp2: AtomicU64::new(0),
            non_finite: AtomicUsize::new(usize::MAX),
        }
    }

    fn store(&self, check: DriftCheck) {
        let bits = check.max_disp2.to_bits();
        self.max_disp2.store(bits, Ordering::Relaxed);
        let first = check.non_finite().unwrap_or(usize::MAX);
        self.non_finite.store(first, Ordering::Relaxed);
    }

    fn load(&self) -> DriftCheck {
        let first = self.non_finite.load(Ordering::Relaxed);
        let max_disp2 = f64::from_bits(self.max_disp2.load(Ordering::Relaxed));
        DriftCheck::new(max_disp2, (first != usize::MAX).then_some(first))
    }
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
        let slots = || (0..blocks.len()).map(|_| Slot::new()).collect();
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
            let check = self.run_block::<D3>(s, t);
            self.slots[s % 2][t].store(check);
            self.done.fetch_add(1, Ordering::Release);
        }
    }

    /// Runs block `t` of section `s` on its private window of records (see
    /// [`kernel::finish`] for the result).
    fn run_block<const D3: bool>(&self, s: usize, t: usize) -> DriftCheck {
        let phase = self.plan.phase(self.g0 + s as u64);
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
    fn result(&self, s: usize) -> DriftCheck {
        self.slots[s % 2]
            .iter()
            .fold(DriftCheck::CLEAN, |all, x| all.merge(x.load()))
    }

    /// Whether the region ends after complete section `s`: its drift met a non-finite
    /// state or needs a neighbour rebuild.
    fn stops_after(&self, s: usize) -> bool {
        let phase = self.plan.phase(self.g0 + s as u64);
        phase.stops(self.result(s), self.half_skin2)
    }

    /// Sections run and the last one's drift result, once every thread has returned.
    fn outcome(&self) -> (u64, DriftCheck) {
        let ran = self.stop_at.load(Ordering::Relaxed).min(self.sections);
        (ran as u64, self.result(ran - 1))
    }
}

/// The two buffers of packed records, current and next at a region's start.
struct Buffers<'a> {
    k2: &'a mut Records<{ planar::LEN }>,
    k2n: &'a mut Records<{ planar::LEN }>,
    k3: &'a mut Records<{ spatial::LEN }>,
    k3n: &'a mut Records<{ spatial::LEN }>,
}

impl<'a> Buffers<'a> {
    /// Exclusive access for a section of parity `p` (0: reads the current buffer).
    fn own(&mut self, p: u64) -> Own<'_> {
        let (a2, b2) = (self.k2.as_mut_slice(), self.k2n.as_mut_slice());
        let (a3, b3) = (self.k3.as_mut_slice(), self.k3n.as_mut_slice());
        if p.is_multiple_of(2) {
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

/// What a region reads ([`Frame`]), the block of all particles, the record buffers, and
/// where and with which windows the partition cuts the block.
struct RegionParts<'a> {
    frame: Frame<'a>,
    whole: Block<'a>,
    bufs: Buffers<'a>,
    cuts: Cuts<'a>,
    windows: &'a mut [Window],
}

/// A region on the calling thread alone: one block, plain loads and stores.
#[inline(always)]
fn run_alone<const D3: bool>(
    fr: &Frame,
    mut whole: Block,
    mut bufs: Buffers,
    span: Span,
) -> (u64, DriftCheck) {
    let sections = span.plan.sections() - span.g0;
    let (mut ran, mut last) = (0, DriftCheck::CLEAN);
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
) -> (u64, DriftCheck) {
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

impl World {
    /// Runs the sections `g0..` of `plan` as one parallel region over the current
    /// rayon pool (the calling thread alone for [`Par::Seq`]), until the plan ends or a
    /// drift needs a neighbour rebuild or met a non-finite state. Returns how many
    /// sections ran and the last one's drift result (see [`kernel::finish`]).
    pub(super) fn region<const D3: bool>(
        &mut self,
        par: Par,
        plan: Plan,
        g0: u64,
    ) -> (u64, DriftCheck) {
        let threads = match par {
            Par::Seq => 1,
            Par::Rayon => rayon::current_num_threads().max(1),
        };
        self.partition(threads);
        self.size_buffers::<D3>();
        let span = Span {
            plan,
            g0,
            half_skin2: 0.25 * self.nl.skin.powi(2),
        };
        let parts = self.region_parts::<D3>();
        let (ran, last) = if threads == 1 {
            run_alone::<D3>(&parts.frame, parts.whole, parts.bufs, span)
        } else {
            let kins = parts.bufs.shared();
            run_shared::<D3>(
                parts.frame,
                parts.whole,
                parts.windows,
                parts.cuts,
                kins,
                span,
            )
        };
        self.close_region(plan, g0, ran, threads);
        (ran, last)
    }

    /// The world's data as a region works on it.
    fn region_parts<const D3: bool>(&mut self) -> RegionParts<'_> {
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
        let frame = Frame {
            pairs: &self.nl.pairs,
            coef: &self.nl.coef,
            model: self.model,
            terms: self.terms,
            mixed: self.pairs.is_some(),
            pair_mu: &self.pair_mu,
            wall_mu: &self.wall_mu,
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
        let cuts = Cuts {
            bounds: &part.bounds,
            pair_bounds: &part.pair_bounds,
            in_bounds: &part.in_bounds,
            stride: self.walls.len().max(1),
        };
        RegionParts {
            frame,
            whole,
            bufs,
            cuts,
            windows: &mut part.windows,
        }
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
