//! An indexed 4-ary min-heap with decrease-key: each vertex is in the heap at most once, so a
//! vertex whose tentative value drops many times (as in fast marching, where every accepted
//! neighbour may lower it) costs one sift-up each time instead of one more entry to pop.

/// Not in the heap.
const ABSENT: u32 = u32::MAX;

pub(crate) struct IndexedHeap {
    /// `(key, vertex)`, heap-ordered by key.
    items: Vec<(f64, u32)>,
    /// Each vertex's slot in `items`, or `ABSENT`.
    slot: Vec<u32>,
}

impl IndexedHeap {
    pub(crate) fn new(n_vertices: usize) -> Self {
        Self {
            items: Vec::new(),
            slot: vec![ABSENT; n_vertices],
        }
    }

    /// Whether `vertex` is in the heap.
    pub(crate) fn contains(&self, vertex: u32) -> bool {
        self.slot[vertex as usize] != ABSENT
    }

    /// Inserts `vertex` with `key`, or lowers its key if it is in the heap with a larger one.
    pub(crate) fn push_or_decrease(&mut self, vertex: u32, key: f64) {
        let at = self.slot[vertex as usize];
        if at == ABSENT {
            self.items.push((key, vertex));
            self.sift_up(self.items.len() - 1);
        } else if key < self.items[at as usize].0 {
            self.items[at as usize].0 = key;
            self.sift_up(at as usize);
        }
    }

    /// The vertex with the smallest key, left in the heap.
    pub(crate) fn peek(&self) -> Option<u32> {
        self.items.first().map(|item| item.1)
    }

    /// The vertex with the smallest key, removed.
    pub(crate) fn pop(&mut self) -> Option<(f64, u32)> {
        let top = *self.items.first()?;
        let last = self.items.pop().expect("not empty");
        self.slot[top.1 as usize] = ABSENT;
        if !self.items.is_empty() {
            self.items[0] = last;
            self.sift_down(0);
        }
        Some(top)
    }

    /// Keys only: ties pop in an order fixed by the sequence of operations, so results are
    /// deterministic without comparing vertex numbers.
    fn less(a: (f64, u32), b: (f64, u32)) -> bool {
        a.0 < b.0
    }

    fn sift_up(&mut self, mut at: usize) {
        let item = self.items[at];
        while at > 0 {
            let parent = (at - 1) / 4;
            if !Self::less(item, self.items[parent]) {
                break;
            }
            self.put(at, self.items[parent]);
            at = parent;
        }
        self.put(at, item);
    }

    /// Stores `item` in slot `at` and records where it is.
    fn put(&mut self, at: usize, item: (f64, u32)) {
        self.items[at] = item;
        self.slot[item.1 as usize] = at as u32;
    }

    fn sift_down(&mut self, mut at: usize) {
        let item = self.items[at];
        let len = self.items.len();
        loop {
            let first = 4 * at + 1;
            if first >= len {
                break;
            }
            let mut best = first;
            for child in first + 1..(first + 4).min(len) {
                if Self::less(self.items[child], self.items[best]) {
                    best = child;
                }
            }
            if !Self::less(self.items[best], item) {
                break;
            }
            self.put(at, self.items[best]);
            at = best;
        }
        self.put(at, item);
    }
}

#[cfg(test)]
mod tests {
    use super::IndexedHeap;
    use mesh::SplitMix64;

    #[test]
    fn pops_in_key_order_after_random_decreases() {
        let mut rng = SplitMix64::new(9);
        for _ in 0..200 {
            let n = 1 + rng.below(60);
            let mut heap = IndexedHeap::new(n);
            let mut best = vec![f64::INFINITY; n];
            for _ in 0..rng.below(200) {
                let v = rng.below(n);
                let key = (rng.below(20) as f64) * 0.5;
                heap.push_or_decrease(v as u32, key);
                best[v] = best[v].min(key);
            }
            let mut expected: Vec<(f64, u32)> = best
                .iter()
                .enumerate()
                .filter(|(_, k)| k.is_finite())
                .map(|(v, &k)| (k, v as u32))
                .collect();
            expected.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut popped: Vec<(f64, u32)> = std::iter::from_fn(|| {
                let top = heap.peek();
                let item = heap.pop();
                assert_eq!(top, item.map(|i| i.1), "peek names what pop removes");
                item
            })
            .collect();
            assert!(popped.windows(2).all(|w| w[0].0 <= w[1].0), "in key order");
            popped.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            assert_eq!(popped, expected, "each vertex once, with its smallest key");
        }
    }
}
