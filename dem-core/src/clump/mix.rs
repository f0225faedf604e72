//! A mixture of clump templates by mass fraction.

use super::{ClumpError, ClumpTemplate};

/// Clump templates with the mass fraction of the bulk each makes up.
///
/// Fractions are normalised to sum to 1 on construction; the sum as given is kept
/// ([`given_total`](Self::given_total)) so a report can say when a source's percentages did not add
/// up to 100.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeMix {
    /// Templates and their normalised mass fractions, each in [0, 1], summing to 1.
    entries: Vec<(ClumpTemplate, f64)>,
    /// The sum of the fractions as given, before normalisation.
    given_total: f64,
}

impl ShapeMix {
    /// A mix from templates and mass fractions in any unit (fractions, percentages, grams):
    /// each must be finite and ≥ 0, and at least one > 0. They are divided by their sum.
    pub fn new(entries: Vec<(ClumpTemplate, f64)>) -> Result<Self, ClumpError> {
        if entries.is_empty() {
            return Err(ClumpError::EmptyMix);
        }
        for (index, (template, fraction)) in entries.iter().enumerate() {
            if !(fraction.is_finite() && *fraction >= 0.0) {
                return Err(ClumpError::BadFraction { index, name: template.name().to_owned(), fraction: *fraction });
            }
        }
        let given_total: f64 = entries.iter().map(|(_, f)| f).sum();
        if given_total <= 0.0 {
            return Err(ClumpError::ZeroFractions(given_total));
        }
        let entries = entries.into_iter().map(|(t, f)| (t, f / given_total)).collect();
        Ok(Self { entries, given_total })
    }

    /// One template, all of the mass.
    pub fn single(template: ClumpTemplate) -> Self {
        Self { entries: vec![(template, 1.0)], given_total: 1.0 }
    }

    /// Templates and normalised mass fractions (summing to 1), in the order given.
    pub fn entries(&self) -> &[(ClumpTemplate, f64)] {
        &self.entries
    }

    /// The sum of the fractions as given, before normalisation.
    pub fn given_total(&self) -> f64 {
        self.given_total
    }

    /// How many templates the mix holds.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Always false: a mix has at least one template.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere() -> ClumpTemplate {
        ClumpTemplate::single_sphere(1e-3).unwrap()
    }

    #[test]
    fn fractions_are_normalised_and_their_given_sum_kept() {
        let mix = ShapeMix::new(vec![(sphere(), 30.0), (sphere(), 10.0)]).unwrap();
        assert_eq!(mix.entries()[0].1, 0.75);
        assert_eq!(mix.entries()[1].1, 0.25);
        assert_eq!(mix.given_total(), 40.0);
    }

    #[test]
    fn negative_nan_and_all_zero_fractions_are_refused() {
        assert!(matches!(
            ShapeMix::new(vec![(sphere(), 1.0), (sphere(), -0.1)]),
            Err(ClumpError::BadFraction { index: 1, .. })
        ));
        assert!(matches!(ShapeMix::new(vec![(sphere(), f64::NAN)]), Err(ClumpError::BadFraction { index: 0, .. })));
        assert_eq!(ShapeMix::new(vec![(sphere(), 0.0)]), Err(ClumpError::ZeroFractions(0.0)));
        assert_eq!(ShapeMix::new(vec![]), Err(ClumpError::EmptyMix));
    }

    #[test]
    fn a_zero_fraction_entry_is_kept_with_share_zero() {
        let mix = ShapeMix::new(vec![(sphere(), 0.0), (sphere(), 2.0)]).unwrap();
        assert_eq!(mix.entries()[0].1, 0.0);
        assert_eq!(mix.entries()[1].1, 1.0);
    }
}
