//! The particles cut into contiguous blocks, one per thread, with each block's incoming
//! pairs and its window of records (see the `kernel` module).

use super::{Dimension, World};
use crate::kernel::Window;
use crate::slot::{planar, spatial};

/// Particles split into contiguous blocks, one per thread (see the `kernel` module).
/// Derived from the neighbour list; not part of the state.
#[derive(Debug, Clone, Default)]
pub(super) struct Partition {
    /// Threads and neighbour build it was made for (0 threads: none yet).
    threads: usize,
    builds: u64,
    /// Block `t` holds particles `bounds[t]..bounds[t + 1]`, pairs
    /// `pair_bounds[t]..pair_bounds[t + 1]` and incoming pairs
    /// `incoming[in_bounds[t]..in_bounds[t + 1]]`.
    pub(super) bounds: Vec<usize>,
    pub(super) pair_bounds: Vec<usize>,
    pub(super) incoming: Vec<u32>,
    pub(super) in_bounds: Vec<usize>,
    /// The incoming pairs' own copies of the tangential history.
    pub(super) cross_hist: Vec<[f64; 3]>,
    /// Each block's private records (own particles and halo).
    pub(super) windows: Vec<Window>,
}

impl Partition {
    /// `n` particles with `pairs` (sorted by first particle) into `threads` blocks,
    /// balanced by particles and pairs; each block's incoming pairs; and, for more than
    /// one block, each block's window of records and the part of it others read.
    fn build(&mut self, pairs: &[[u32; 2]], n: usize, threads: usize, d3: bool) {
        self.balance(pairs, n, threads);
        self.find_incoming(pairs);
        self.windows.clear();
        if threads > 1 {
            self.build_windows(pairs, d3);
        }
        self.threads = threads;
    }

    /// Block bounds that balance particles and pairs, and the pairs of each block.
    fn balance(&mut self, pairs: &[[u32; 2]], n: usize, threads: usize) {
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
    }

    /// The pairs reaching into a later block, listed under that block in pair order.
    fn find_incoming(&mut self, pairs: &[[u32; 2]]) {
        let threads = self.bounds.len() - 1;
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
            let buf2 = || vec![[0.0; planar::LEN]; len2];
            let buf3 = || vec![[0.0; spatial::LEN]; len3];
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

impl World {
    /// Blocks of particles for `threads` threads (see [`Partition::build`]), made anew
    /// after a neighbour build or a change of thread count, with fresh copies of the
    /// incoming pairs' history.
    pub(super) fn partition(&mut self, threads: usize) {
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
}
