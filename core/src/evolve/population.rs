use crate::capacity::Rank;
use crate::kinematics::Model;

/// Candidate models with their error h (eq. 4) and miss count in the current
/// iteration. The order of the slots breaks ties in h: a lower slot wins.
#[derive(Clone, Debug, Default)]
pub struct Population<const P: usize> {
    models: heapless::Vec<Model, P>,
    ranks: heapless::Vec<Rank, P>,
    error: heapless::Vec<f32, P>,
    misses: heapless::Vec<u16, P>,
}

impl<const P: usize> Population<P> {
    pub fn new() -> Self {
        Population {
            models: heapless::Vec::new(),
            ranks: heapless::Vec::new(),
            error: heapless::Vec::new(),
            misses: heapless::Vec::new(),
        }
    }

    /// Appends a model with zero error; `false` when full.
    pub fn push(&mut self, model: Model, rank: Rank) -> bool {
        // The four vectors always have one length: either the first push
        // is refused (full) or all four succeed.
        self.models.push(model).is_ok()
            && self.ranks.push(rank).is_ok()
            && self.error.push(0.0).is_ok()
            && self.misses.push(0).is_ok()
    }

    pub fn clear(&mut self) {
        self.models.clear();
        self.ranks.clear();
        self.error.clear();
        self.misses.clear();
    }

    pub fn len(&self) -> usize {
        self.models.len()
    }

    pub fn is_empty(&self) -> bool {
        self.models.is_empty()
    }

    pub fn models(&self) -> &[Model] {
        &self.models
    }

    pub fn ranks(&self) -> &[Rank] {
        &self.ranks
    }

    /// h: the summed prediction error of each model in this iteration.
    pub fn error(&self) -> &[f32] {
        &self.error
    }

    /// Tests in this iteration where the model's majority prediction
    /// (`c_m > 0.5`) was wrong.
    pub fn misses(&self) -> &[u16] {
        &self.misses
    }

    pub fn contains_rank(&self, rank: Rank) -> bool {
        self.ranks.contains(&rank)
    }

    /// Eq. 4: `h += |c·1 − c_m|` for one test with sensor output `collided`
    /// and predictions `c_m` (one per slot).
    pub fn record(&mut self, collided: bool, predicted: &[f32]) {
        let c = if collided { 1.0 } else { 0.0 };
        for ((h, misses), c_m) in self
            .error
            .iter_mut()
            .zip(self.misses.iter_mut())
            .zip(predicted)
        {
            let miss = libm::fabsf(c - c_m);
            *h += miss;
            if miss > 0.5 {
                *misses = misses.saturating_add(1);
            }
        }
    }

    /// Whether slot `a` is fitter than slot `b`: lower h, then lower slot.
    #[inline]
    pub fn fitter(&self, a: usize, b: usize) -> bool {
        let (ha, hb) = (self.error.get(a), self.error.get(b));
        match (ha, hb) {
            (Some(ha), Some(hb)) => ha < hb || (ha == hb && a < b),
            (Some(_), None) => true,
            _ => false,
        }
    }

    /// The slot of the fittest model; `None` when empty.
    pub fn fittest(&self) -> Option<usize> {
        (0..self.len()).reduce(|best, i| if self.fitter(i, best) { i } else { best })
    }

    /// Writes the slots of the `k` fittest models, fittest first, into
    /// `out[..k]`; returns how many were written.
    pub fn fittest_k(&self, k: usize, out: &mut [u16]) -> usize {
        let k = k.min(self.len()).min(out.len());
        // Partial insertion sort: k and the population are small.
        let mut filled = 0;
        for i in 0..self.len() {
            let mut at = filled;
            while at > 0
                && out
                    .get(at - 1)
                    .is_some_and(|&prev| self.fitter(i, usize::from(prev)))
            {
                at -= 1;
            }
            if at >= k {
                continue;
            }
            let end = filled.min(k - 1);
            if let Some(window) = out.get_mut(at..=end) {
                window.rotate_right(1);
                if let Some(first) = window.first_mut() {
                    *first = i as u16;
                }
            }
            filled = (filled + 1).min(k);
        }
        filled
    }
}
