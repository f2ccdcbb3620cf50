//! TOML arrays of a fixed number of entries.
//!
//! serde's arrays (`[f64; 2]`) and tuples read the entries they need from a sequence and leave the
//! rest to the deserializer, and toml's drops them unseen: `stretch = [1.5, 1.0, 7.0]` was read as
//! `[1.5, 1.0]`. The types here read every entry and refuse a count other than theirs, so the error
//! (through `serde_path_to_error`) names the key, the index of a list entry (`voltage.points[1]`),
//! the count found and the count allowed.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{Error, Expected, IgnoredAny, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer};

/// The next entry of `seq`, of which `k` were read; too few entries is an error naming how many
/// there are and what is `expected`.
fn entry<'de, T: Deserialize<'de>, A: SeqAccess<'de>>(
    seq: &mut A,
    k: usize,
    expected: &dyn Expected,
) -> Result<T, A::Error> {
    seq.next_element()?.ok_or_else(|| A::Error::invalid_length(k, expected))
}

/// The end of `seq`, of which `taken` entries were read: more entries is an error naming how many
/// there are and what is `expected`.
fn end<'de, A: SeqAccess<'de>>(mut seq: A, taken: usize, expected: &dyn Expected) -> Result<(), A::Error> {
    let mut len = taken;
    while seq.next_element::<IgnoredAny>()?.is_some() {
        len += 1;
    }
    if len == taken {
        Ok(())
    } else {
        Err(A::Error::invalid_length(len, expected))
    }
}

/// An array of exactly `N` entries of one type: `[lambda1, lambda2]`, `[nx, ny]`, `[t, E]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exactly<T, const N: usize>(pub [T; N]);

impl<'de, T: Deserialize<'de> + Default, const N: usize> Deserialize<'de> for Exactly<T, N> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Entries<T, const N: usize>(PhantomData<T>);
        impl<'de, T: Deserialize<'de> + Default, const N: usize> Visitor<'de> for Entries<T, N> {
            type Value = Exactly<T, N>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "an array of exactly {N} entries")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut entries: [T; N] = std::array::from_fn(|_| T::default());
                for (k, e) in entries.iter_mut().enumerate() {
                    *e = entry(&mut seq, k, &self)?;
                }
                end(seq, N, &self)?;
                Ok(Exactly(entries))
            }
        }
        deserializer.deserialize_seq(Entries::<T, N>(PhantomData))
    }
}

/// An entry of `initial.modes`: exactly `[m1, m2, amplitude]`, integers m1, m2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode(pub i64, pub i64, pub f64);

impl<'de> Deserialize<'de> for Mode {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Entries;
        impl<'de> Visitor<'de> for Entries {
            type Value = Mode;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("exactly 3 entries [m1, m2, amplitude]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Mode, A::Error> {
                let m1 = entry(&mut seq, 0, &self)?;
                let m2 = entry(&mut seq, 1, &self)?;
                let amplitude = entry(&mut seq, 2, &self)?;
                end(seq, 3, &self)?;
                Ok(Mode(m1, m2, amplitude))
            }
        }
        deserializer.deserialize_seq(Entries)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize)]
    struct Doc {
        pair: Exactly<f64, 2>,
        modes: Vec<Mode>,
    }

    fn read(text: &str) -> Result<Doc, String> {
        crate::io::toml::parse(text).map_err(|e| e.summary())
    }

    #[test]
    fn exactly_the_right_count_is_read() {
        let d = read("pair = [1, 2.5]\nmodes = [[1, -2, 3], [0, 0, 1e-3]]").unwrap();
        assert_eq!(d.pair, Exactly([1.0, 2.5]));
        assert_eq!(d.modes, [Mode(1, -2, 3.0), Mode(0, 0, 1e-3)]);
    }

    #[test]
    fn too_many_or_too_few_entries_are_named_with_the_count() {
        let e = read("pair = [1, 2, 7]\nmodes = []").unwrap_err();
        assert_eq!(e, "pair: invalid length 3, expected an array of exactly 2 entries");
        let e = read("pair = [1]\nmodes = []").unwrap_err();
        assert_eq!(e, "pair: invalid length 1, expected an array of exactly 2 entries");
        let e = read("pair = [1, 2]\nmodes = [[1, 0, 1], [1, 0, 1, 5, 6]]").unwrap_err();
        assert_eq!(
            e,
            "modes[1]: invalid length 5, expected exactly 3 entries [m1, m2, amplitude]"
        );
        let e = read("pair = [1, 2]\nmodes = [[1, 0]]").unwrap_err();
        assert_eq!(
            e,
            "modes[0]: invalid length 2, expected exactly 3 entries [m1, m2, amplitude]"
        );
        // the entries keep their types
        assert!(read("pair = [1, 2]\nmodes = [[1.5, 0, 1]]")
            .unwrap_err()
            .starts_with("modes[0][0]"));
        assert!(read("pair = [1, \"x\"]\nmodes = []")
            .unwrap_err()
            .starts_with("pair[1]"));
    }
}
