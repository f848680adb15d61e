//! Fixed-size arrays in a scenario file read with their length checked: serde's arrays take the
//! first N elements of a longer list and drop the rest without a word.

use serde::de::{Deserializer, Error, SeqAccess, Visitor};

/// Deserializes exactly `N` numbers (`#[serde(deserialize_with = "exact_array::numbers")]`): a
/// list of another length is an error saying how many were expected and found (the TOML parser
/// adds the key and line).
pub fn numbers<'de, D: Deserializer<'de>, const N: usize>(
    deserializer: D,
) -> Result<[f64; N], D::Error> {
    struct Numbers<const N: usize>;

    impl<'de, const N: usize> Visitor<'de> for Numbers<N> {
        type Value = [f64; N];

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "a list of exactly {N} numbers")
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
            let mut values = [0.0; N];
            for (index, value) in values.iter_mut().enumerate() {
                *value = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::invalid_length(index, &self))?;
            }
            let mut found = N;
            while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                found += 1;
            }
            if found > N {
                return Err(A::Error::invalid_length(found, &self));
            }
            Ok(values)
        }
    }

    deserializer.deserialize_seq(Numbers::<N>)
}

#[cfg(test)]
mod tests {
    #[derive(Debug, serde::Deserialize)]
    struct Point {
        #[serde(deserialize_with = "super::numbers")]
        p: [f64; 3],
    }

    #[test]
    fn a_list_of_another_length_is_refused_with_the_key() {
        let ok: Point = toml::from_str("p = [1.0, 2.0, 3.0]").unwrap();
        assert_eq!(ok.p, [1.0, 2.0, 3.0]);
        for text in [
            "p = [1.0, 2.0, 3.0, 9.0]",
            "p = [1.0, 2.0]",
            "p = [1.0, 2.0, 3.0, \"x\"]",
        ] {
            let error = toml::from_str::<Point>(text).unwrap_err().to_string();
            assert!(error.contains("exactly 3 numbers"), "{text}: {error}");
            assert!(error.contains("p = ["), "{text}: {error}");
        }
    }
}
