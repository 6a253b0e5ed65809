//! A small binary encoding for cached descriptions and per-pair records: little-endian numbers,
//! length-prefixed sequences. Decoding checks every length and that nothing is left over, so a
//! payload of the wrong shape decodes to `None`, never to wrong values.

/// Appends values to a byte buffer.
#[derive(Debug, Default)]
pub struct Encoder {
    bytes: Vec<u8>,
}

impl Encoder {
    /// An empty buffer.
    pub fn new() -> Self {
        Self::default()
    }

    /// The bytes written.
    pub fn finish(self) -> Vec<u8> {
        self.bytes
    }

    /// A count or index.
    pub fn usize(&mut self, value: usize) -> &mut Self {
        self.bytes.extend_from_slice(&(value as u64).to_le_bytes());
        self
    }

    /// A number, bit for bit.
    pub fn f64(&mut self, value: f64) -> &mut Self {
        self.bytes.extend_from_slice(&value.to_le_bytes());
        self
    }

    /// A flag.
    pub fn bool(&mut self, value: bool) -> &mut Self {
        self.bytes.push(u8::from(value));
        self
    }

    /// Numbers, with their count.
    pub fn f64s(&mut self, values: &[f64]) -> &mut Self {
        self.usize(values.len());
        for &v in values {
            self.f64(v);
        }
        self
    }

    /// Points, with their count.
    pub fn points(&mut self, points: &[[f64; 3]]) -> &mut Self {
        self.usize(points.len());
        for p in points {
            for &c in p {
                self.f64(c);
            }
        }
        self
    }

    /// Counts or indices, with their count.
    pub fn usizes(&mut self, values: &[usize]) -> &mut Self {
        self.usize(values.len());
        for &v in values {
            self.usize(v);
        }
        self
    }
}

/// Reads values back in the order they were written.
#[derive(Debug)]
pub struct Decoder<'a> {
    bytes: &'a [u8],
}

impl<'a> Decoder<'a> {
    /// A reader of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes }
    }

    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if self.bytes.len() < n {
            return None;
        }
        let (head, rest) = self.bytes.split_at(n);
        self.bytes = rest;
        Some(head)
    }

    /// `value` if every byte was read, else `None`.
    pub fn finish<T>(self, value: T) -> Option<T> {
        self.bytes.is_empty().then_some(value)
    }

    /// A count or index.
    pub fn usize(&mut self) -> Option<usize> {
        usize::try_from(u64::from_le_bytes(self.take(8)?.try_into().ok()?)).ok()
    }

    /// A number.
    pub fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }

    /// A flag (only 0 or 1 are accepted).
    pub fn bool(&mut self) -> Option<bool> {
        match self.take(1)?[0] {
            0 => Some(false),
            1 => Some(true),
            _ => None,
        }
    }

    /// A count that the remaining bytes can hold at `size` bytes an item.
    fn count(&mut self, size: usize) -> Option<usize> {
        let n = self.usize()?;
        (n.checked_mul(size)? <= self.bytes.len()).then_some(n)
    }

    /// Numbers written by [`Encoder::f64s`].
    pub fn f64s(&mut self) -> Option<Vec<f64>> {
        let n = self.count(8)?;
        (0..n).map(|_| self.f64()).collect()
    }

    /// Points written by [`Encoder::points`].
    pub fn points(&mut self) -> Option<Vec<[f64; 3]>> {
        let n = self.count(24)?;
        (0..n)
            .map(|_| Some([self.f64()?, self.f64()?, self.f64()?]))
            .collect()
    }

    /// Counts written by [`Encoder::usizes`].
    pub fn usizes(&mut self) -> Option<Vec<usize>> {
        let n = self.count(8)?;
        (0..n).map(|_| self.usize()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_and_wrong_shapes_are_refused() {
        let mut e = Encoder::new();
        e.usize(7)
            .f64(-0.1)
            .bool(true)
            .f64s(&[1.5, f64::MAX])
            .points(&[[1.0, 2.0, 3.0]])
            .usizes(&[4, 5]);
        let bytes = e.finish();
        let read = |bytes: &[u8]| {
            let mut d = Decoder::new(bytes);
            let value = (
                d.usize()?,
                d.f64()?,
                d.bool()?,
                d.f64s()?,
                d.points()?,
                d.usizes()?,
            );
            d.finish(value)
        };
        let (n, x, flag, xs, points, counts) = read(&bytes).expect("decodes");
        assert_eq!((n, x.to_bits(), flag), (7, (-0.1f64).to_bits(), true));
        assert_eq!(xs, vec![1.5, f64::MAX]);
        assert_eq!(points, vec![[1.0, 2.0, 3.0]]);
        assert_eq!(counts, vec![4, 5]);
        // Every truncation, and a byte too many, fail.
        for len in 0..bytes.len() {
            assert!(read(&bytes[..len]).is_none(), "truncated to {len}");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(read(&longer).is_none());
        // A huge count cannot make the decoder allocate.
        let mut e = Encoder::new();
        e.usize(usize::MAX / 2);
        assert!(Decoder::new(&e.finish()).f64s().is_none());
    }
}
