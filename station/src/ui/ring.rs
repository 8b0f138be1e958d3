//! A fixed-capacity ring buffer: the shape of every history the screen draws (IMU signals, the terrain
//! strip, gait switches). Pushing never allocates; when full, the oldest value is overwritten.

/// Holds the newest `CAPACITY` values pushed, oldest first when iterated.
#[derive(Debug, Clone, PartialEq)]
pub struct Ring<T, const CAPACITY: usize> {
    values: [T; CAPACITY],
    start: usize,
    len: usize,
}

impl<T: Copy + Default, const CAPACITY: usize> Default for Ring<T, CAPACITY> {
    fn default() -> Self {
        Ring {
            values: [T::default(); CAPACITY],
            start: 0,
            len: 0,
        }
    }
}

impl<T: Copy + Default, const CAPACITY: usize> Ring<T, CAPACITY> {
    /// An empty ring.
    pub fn new() -> Self {
        Self::default()
    }

    /// Append `value`, overwriting the oldest one when the ring is full.
    pub fn push(&mut self, value: T) {
        if CAPACITY == 0 {
            return;
        }
        if self.len < CAPACITY {
            self.values[(self.start + self.len) % CAPACITY] = value;
            self.len += 1;
        } else {
            self.values[self.start] = value;
            self.start = (self.start + 1) % CAPACITY;
        }
    }

    /// Remove every value.
    pub fn clear(&mut self) {
        self.start = 0;
        self.len = 0;
    }

    /// How many values are held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The most values the ring holds.
    pub const fn capacity(&self) -> usize {
        CAPACITY
    }

    /// The newest value.
    pub fn latest(&self) -> Option<T> {
        self.len
            .checked_sub(1)
            .map(|last| self.values[(self.start + last) % CAPACITY])
    }

    /// Values from oldest to newest.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = T> + ExactSizeIterator + '_ {
        (0..self.len).map(move |index| self.values[(self.start + index) % CAPACITY])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_newest_values_in_order() {
        let mut ring: Ring<u32, 3> = Ring::new();
        assert!(ring.is_empty());
        assert_eq!(ring.latest(), None);
        for value in 1..=5 {
            ring.push(value);
        }
        assert_eq!(ring.iter().collect::<Vec<_>>(), vec![3, 4, 5]);
        assert_eq!(ring.iter().rev().collect::<Vec<_>>(), vec![5, 4, 3]);
        assert_eq!(ring.latest(), Some(5));
        assert_eq!(ring.len(), 3);
        ring.clear();
        assert!(ring.is_empty());
    }

    #[test]
    fn partial_fill_iterates_what_was_pushed() {
        let mut ring: Ring<u8, 4> = Ring::new();
        ring.push(7);
        ring.push(8);
        assert_eq!(ring.iter().collect::<Vec<_>>(), vec![7, 8]);
        assert_eq!(ring.capacity(), 4);
    }

    #[test]
    fn zero_capacity_never_panics() {
        let mut ring: Ring<u8, 0> = Ring::new();
        ring.push(1);
        assert!(ring.is_empty());
        assert_eq!(ring.latest(), None);
    }
}
