//! Neural transport delays: the sensor record read back at `t - delay`.
//!
//! GH2010's reflexes see each signal after a one-way delay (20 ms for the ankle muscles, 10 ms
//! for the knee, 5 ms for the hip and trunk). The body's substeps need not be equal (the
//! co-simulation step decides them), so every substep's sensor snapshot is stored with its
//! time and a delayed read interpolates linearly between the two snapshots around `t - delay`
//! (exact when the delay is a whole number of substeps). Before the record reaches back far
//! enough the oldest snapshot is returned (the state the body started in). The ring is
//! allocated once, for the longest delay at the shortest substep, so pushing and reading
//! never allocate.

/// A fixed-capacity record of `(time, snapshot)` samples.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DelayLine<const N: usize> {
    times: Vec<f64>,
    /// `N` values per sample, sample after sample.
    values: Vec<f64>,
    /// Index of the newest sample.
    head: usize,
    len: usize,
}

impl<const N: usize> DelayLine<N> {
    /// A record holding `capacity` samples (at least 2).
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(2);
        DelayLine {
            times: vec![0.0; capacity],
            values: vec![0.0; capacity * N],
            head: 0,
            len: 0,
        }
    }

    /// The capacity a delay of `delay` needs at substeps of at least `min_step`.
    pub fn capacity_for(delay: f64, min_step: f64) -> usize {
        (delay / min_step).ceil() as usize + 3
    }

    /// Forgets every sample.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Records `value` at `time` (times must not decrease); the oldest sample is dropped when full.
    pub fn push(&mut self, time: f64, value: [f64; N]) {
        let cap = self.times.len();
        self.head = if self.len == 0 {
            0
        } else {
            (self.head + 1) % cap
        };
        self.times[self.head] = time;
        self.values[self.head * N..(self.head + 1) * N].copy_from_slice(&value);
        self.len = (self.len + 1).min(cap);
    }

    /// The `i`-th newest sample (0 = newest).
    fn back(&self, i: usize) -> (f64, &[f64]) {
        let cap = self.times.len();
        let k = (self.head + cap - i) % cap;
        (self.times[k], &self.values[k * N..(k + 1) * N])
    }

    fn array(v: &[f64]) -> [f64; N] {
        let mut out = [0.0; N];
        out.copy_from_slice(v);
        out
    }

    /// The record at `time`, linearly interpolated; clamped to the oldest and newest samples.
    /// `None` while empty.
    pub fn at(&self, time: f64) -> Option<[f64; N]> {
        if self.len == 0 {
            return None;
        }
        let (t_new, v_new) = self.back(0);
        if time >= t_new {
            return Some(Self::array(v_new));
        }
        // The newest sample at or before `time`: times never decrease, so the samples at or
        // before it are the oldest `older` ones (a binary search; a scan from the newest read
        // 80 samples for a 20 ms delay at 0.25 ms substeps, three times a substep).
        let older = self.count_at_or_before(time);
        if older == 0 {
            return Some(Self::array(self.back(self.len - 1).1));
        }
        let i = self.len - older;
        Some(Self::between(self.back(i), self.back(i - 1), time))
    }

    /// The linear interpolation at `time` between the samples `(t0, v0)` and `(t1, v1)`, the
    /// newer one's value when they share a time.
    fn between((t0, v0): (f64, &[f64]), (t1, v1): (f64, &[f64]), time: f64) -> [f64; N] {
        let w = if t1 > t0 {
            (time - t0) / (t1 - t0)
        } else {
            1.0
        };
        let mut out = [0.0; N];
        for j in 0..N {
            out[j] = v0[j] + w * (v1[j] - v0[j]);
        }
        out
    }

    /// How many samples have a time at or before `time` (they are the oldest ones).
    fn count_at_or_before(&self, time: f64) -> usize {
        // Chronological index j is the (len - 1 - j)-th newest.
        let (mut lo, mut hi) = (0, self.len);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.back(self.len - 1 - mid).0 <= time {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_back_exactly_on_a_whole_number_of_steps() {
        let mut d = DelayLine::<1>::new(DelayLine::<1>::capacity_for(0.02, 1e-3));
        for k in 0..100 {
            d.push(k as f64 * 1e-3, [k as f64]);
        }
        let t = 99e-3;
        assert_eq!(d.at(t - 0.02).unwrap()[0], 79.0);
        assert!((d.at(t - 0.0205).unwrap()[0] - 78.5).abs() < 1e-9);
    }

    #[test]
    fn interpolates_on_unequal_steps_and_clamps_at_the_start() {
        let mut d = DelayLine::<2>::new(50);
        assert!(d.at(0.0).is_none());
        d.push(0.0, [1.0, -1.0]);
        assert_eq!(d.at(-0.01).unwrap(), [1.0, -1.0]);
        d.push(0.003, [4.0, 2.0]);
        d.push(0.004, [5.0, 0.0]);
        let v = d.at(0.001).unwrap();
        assert!((v[0] - 2.0).abs() < 1e-12 && (v[1] - 0.0).abs() < 1e-12);
        assert_eq!(d.at(0.1).unwrap(), [5.0, 0.0]);
    }

    /// The binary search reads what the scan from the newest read, on steps equal, unequal and
    /// repeated (two samples at one time), for times before, between, on and after samples.
    #[test]
    fn the_search_finds_the_sample_a_scan_finds() {
        fn scan<const N: usize>(d: &DelayLine<N>, time: f64) -> Option<[f64; N]> {
            let (t_new, v_new) = d.back(0);
            if time >= t_new {
                return Some(DelayLine::<N>::array(v_new));
            }
            // The interpolation is the same; what the search changed is the bracket it finds.
            for i in 1..d.len {
                if d.back(i).0 <= time {
                    return Some(DelayLine::<N>::between(d.back(i), d.back(i - 1), time));
                }
            }
            Some(DelayLine::<N>::array(d.back(d.len - 1).1))
        }
        let mut d = DelayLine::<2>::new(37);
        let mut t = 0.0;
        for k in 0..200 {
            // Steps of 0.25, 0.5 and 0 ms in turn; the ring wraps several times.
            t += [2.5e-4, 5e-4, 0.0][k % 3];
            d.push(t, [k as f64, (k as f64).sqrt()]);
            for probe in 0..60 {
                let at = t - 0.03 + probe as f64 * 6e-4;
                assert_eq!(d.at(at), scan(&d, at), "k {k}, at {at}");
            }
        }
    }
}
