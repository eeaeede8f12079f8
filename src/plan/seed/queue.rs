//! The lattice searches' priority queue: an indexed 4-ary heap with decrease-key, which pops
//! the nodes a lazy `BinaryHeap` would expand, in the same order, for less work.
//!
//! A lazy binary heap pushes a node again each time its cost falls and skips the stale
//! entries as they come off: on the paper's lattice half of its 123,000 pops were stale, and
//! each pop sifted through ten levels (about 350 instructions). Here each node has at most one
//! entry, whose key falls in place, and four children per level halve the depth.
//!
//! The order stays the binary heap's, so that the geodesics do not change: the key is
//! (cost, node) as one integer, the cost's bits made to order as [`f64::total_cmp`] does, so
//! ties go to the lower node as they did; and a node's one entry carries the key of its last
//! push, the one entry the lazy heap would not have skipped. (A radix heap, tried first, moved
//! each entry through many of its buckets: costs differ in the low bits of their mantissas.)

/// A min-queue of (cost, node) over nodes `0..n`, one entry per node.
pub(super) struct Queue {
    /// The heap of keys (ordered cost bits << 64 | node); the children of slot i are
    /// 4i + 1 ..= 4i + 4.
    heap: Vec<u128>,
    /// Each node's slot in `heap` (`NOT_IN` when it has none).
    slot: Vec<u32>,
}

const NOT_IN: u32 = u32::MAX;

/// `x`'s bits, reordered so that unsigned order is [`f64::total_cmp`]'s.
fn ordered(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

fn unordered(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

impl Queue {
    /// An empty queue over nodes `0..n`.
    pub(super) fn new(n: usize) -> Self {
        assert!(n < NOT_IN as usize, "a lattice of {n} nodes");
        Queue {
            heap: Vec::new(),
            slot: vec![NOT_IN; n],
        }
    }

    /// Puts `node` in the queue at `cost`, or lowers its key to `cost` if it is there already
    /// (the searches only ever lower a node's cost).
    #[inline]
    pub(super) fn push(&mut self, cost: f64, node: usize) {
        let key = u128::from(ordered(cost)) << 64 | node as u128;
        let at = match self.slot[node] {
            NOT_IN => {
                self.heap.push(key);
                self.heap.len() - 1
            }
            s => {
                let s = s as usize;
                debug_assert!(key <= self.heap[s], "a node's cost only falls");
                self.heap[s] = key;
                s
            }
        };
        self.sift_up(at);
    }

    /// Takes the entry of least cost (the lowest node among equal costs).
    pub(super) fn pop(&mut self) -> Option<(f64, usize)> {
        let top = *self.heap.first()?;
        let last = self.heap.pop().expect("not empty");
        self.slot[top as u64 as usize] = NOT_IN;
        if !self.heap.is_empty() {
            self.heap[0] = last;
            self.sift_down(0);
        }
        Some((unordered((top >> 64) as u64), top as u64 as usize))
    }

    fn place(&mut self, i: usize, key: u128) {
        self.heap[i] = key;
        self.slot[key as u64 as usize] = i as u32;
    }

    fn sift_up(&mut self, mut i: usize) {
        let key = self.heap[i];
        while i > 0 {
            let parent = (i - 1) / 4;
            if self.heap[parent] <= key {
                break;
            }
            self.place(i, self.heap[parent]);
            i = parent;
        }
        self.place(i, key);
    }

    fn sift_down(&mut self, mut i: usize) {
        let key = self.heap[i];
        let n = self.heap.len();
        loop {
            let first = 4 * i + 1;
            if first >= n {
                break;
            }
            let (mut least, mut at) = (self.heap[first], first);
            for c in first + 1..(first + 4).min(n) {
                if self.heap[c] < least {
                    (least, at) = (self.heap[c], c);
                }
            }
            if key <= least {
                break;
            }
            self.place(i, least);
            i = at;
        }
        self.place(i, key);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;

    #[test]
    fn the_order_is_total_cmp_s() {
        let xs = [
            f64::NEG_INFINITY,
            -1e300,
            -1.0,
            -f64::MIN_POSITIVE,
            -0.0,
            0.0,
            f64::MIN_POSITIVE,
            1.0,
            1.0 + f64::EPSILON,
            1e300,
            f64::INFINITY,
        ];
        for w in xs.windows(2) {
            assert!(ordered(w[0]) < ordered(w[1]), "{} < {}", w[0], w[1]);
        }
        for x in xs {
            assert_eq!(unordered(ordered(x)).to_bits(), x.to_bits());
        }
    }

    /// Dijkstra's use of it against a lazy binary heap: costs that fall for nodes already
    /// queued, nodes queued again after they came off, equal costs on different nodes. The
    /// queue must yield the binary heap's non-stale entries, in its order.
    #[test]
    fn it_pops_what_a_lazy_binary_heap_expands() {
        let mut state = 3u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            state >> 33
        };
        let n = 300;
        for round in 0..40 {
            let mut ours = Queue::new(n);
            let mut theirs = BinaryHeap::new();
            // The lazy heap's rule: an entry is stale when its node's cost has fallen since it
            // was pushed.
            let mut cost = vec![f64::INFINITY; n];
            let push = |q: &mut Queue, h: &mut BinaryHeap<_>, cost: &mut [f64], c, k| {
                if c < cost[k] {
                    cost[k] = c;
                    q.push(c, k);
                    h.push(Reverse((ordered(c), k)));
                }
            };
            push(&mut ours, &mut theirs, &mut cost, 0.0, 0);
            let mut popped = 0;
            while let Some((c, k)) = ours.pop() {
                let expected = loop {
                    let Reverse((tc, tk)) = theirs.pop().expect("an entry left");
                    if unordered(tc) <= cost[tk] {
                        break (tc, tk);
                    }
                };
                assert_eq!((ordered(c), k), expected, "round {round}, pop {popped}");
                popped += 1;
                if popped > 4000 {
                    continue;
                }
                // At least one push per pop at first, so that every round runs a while.
                let pushes = next() % 5 + u64::from(popped < 200);
                for _ in 0..pushes {
                    let r = next();
                    let node = (r % n as u64) as usize;
                    let step = match r % 7 {
                        // Ties, and rounding an ulp or so below: a node that came off can be
                        // queued again.
                        0 => 0.0,
                        1 => -c * f64::EPSILON * (r % 3) as f64,
                        _ => (r % 1000) as f64 * 1e-3 * (1.0 + round as f64),
                    };
                    push(&mut ours, &mut theirs, &mut cost, c + step, node);
                }
            }
            while let Some(Reverse((tc, tk))) = theirs.pop() {
                assert!(unordered(tc) > cost[tk], "a live entry left over");
            }
            assert!(popped > 100, "round {round} popped only {popped}");
        }
    }
}
