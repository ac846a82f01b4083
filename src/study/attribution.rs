//! One-at-a-time attribution of a difference between two groups to the rules that make it.
//!
//! The baseline group (e.g. young adults) and the other group (old adults) differ by `K` named
//! changes (Table 1's rules: Vmax, tau_deact, F0M, eps0M, ...). A cell `y(S)` is the model's
//! output with the set `S` of changes applied to the baseline: `y(0)` is the baseline group,
//! `y(all)` the other group. With `D = y(all) - y(0)` the total difference, for each change `k`:
//!
//! ```text
//! apply_k  = y({k}) - y(0)                  the effect of applying k alone to the baseline
//! remove_k = y(all) - y(all \ {k})          the effect of removing k alone from the other group
//! share_apply_k  = apply_k  / D             share_remove_k = remove_k / D
//! interaction_apply  = D - sum_k apply_k    interaction_remove = D - sum_k remove_k
//! ```
//!
//! For a model additive in the changes (`y(S) = y(0) + sum_{k in S} a_k`) both effects of `k`
//! equal `a_k`, the shares sum to 1 and both interaction remainders are 0. Otherwise the two
//! remainders measure, from either end, what the one-at-a-time effects miss (for two changes,
//! `interaction_apply = -interaction_remove = y(all) - y({1}) - y({2}) + y(0)`, the second-order
//! difference). This is the "one-factor-at-a-time" design of Saltelli et al., *Global
//! Sensitivity Analysis: The Primer*, 2008, section 2.4, taken from both ends (Daniel 1973's
//! "one at a time" and its reverse). The shares are `None` when `D = 0`.
//!
//! The cells are listed by [`cells`] (`2 + 2K` sets, as `bool` per change) so that a caller may
//! evaluate them in a batch; [`attribute`] evaluates them through a closure and [`from_outputs`]
//! takes them evaluated.

/// Why an attribution could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AttributionError<E> {
    /// The outputs do not match the cells.
    #[error("{got} outputs for the {expected} cells of {changes} changes")]
    OutputLength {
        expected: usize,
        got: usize,
        changes: usize,
    },
    /// A cell's output is NaN or infinite.
    #[error("cell {cell} ({description}) is {value}: every output must be finite")]
    NonFinite {
        cell: usize,
        description: String,
        value: f64,
    },
    /// The model failed on a cell.
    #[error("cell {cell} ({description}): {source}")]
    Model {
        cell: usize,
        description: String,
        source: E,
    },
}

/// What one change does.
#[derive(Debug, Clone, PartialEq)]
pub struct ChangeEffect {
    /// The change's name.
    pub name: String,
    /// `y({k}) - y(0)`.
    pub apply_alone: f64,
    /// `y(all) - y(all \ {k})`.
    pub remove_alone: f64,
    /// `apply_alone / D`; `None` when `D = 0`.
    pub share_apply: Option<f64>,
    /// `remove_alone / D`; `None` when `D = 0`.
    pub share_remove: Option<f64>,
}

/// The attribution of one cell's group difference (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Attribution {
    /// `y(0)`, the baseline group.
    pub baseline: f64,
    /// `y(all)`, the other group.
    pub other: f64,
    /// `D = y(all) - y(0)`.
    pub total: f64,
    /// One entry per change, in the order given.
    pub changes: Vec<ChangeEffect>,
    /// `D - sum apply_alone`.
    pub interaction_apply: f64,
    /// `D - sum remove_alone`.
    pub interaction_remove: f64,
}

/// The cells to evaluate for `k` changes, in the order [`from_outputs`] expects: none, all,
/// then each change alone (`k` cells), then all but each change (`k` cells).
pub fn cells(k: usize) -> Vec<Vec<bool>> {
    let mut out = vec![vec![false; k], vec![true; k]];
    out.extend((0..k).map(|i| (0..k).map(|j| j == i).collect()));
    out.extend((0..k).map(|i| (0..k).map(|j| j != i).collect()));
    out
}

/// A cell's description for messages: "baseline", "other group", "only X", "all but X".
fn describe(cell: usize, names: &[&str]) -> String {
    let k = names.len();
    match cell {
        0 => "baseline, no change applied".into(),
        1 => "other group, every change applied".into(),
        c if c < 2 + k => format!("only {} applied", names[c - 2]),
        c => format!("every change but {}", names[c - 2 - k]),
    }
}

/// The attribution from the outputs of [`cells`]`(names.len())`, in that order.
pub fn from_outputs<E>(
    names: &[&str],
    outputs: &[f64],
) -> Result<Attribution, AttributionError<E>> {
    let k = names.len();
    if outputs.len() != 2 + 2 * k {
        return Err(AttributionError::OutputLength {
            expected: 2 + 2 * k,
            got: outputs.len(),
            changes: k,
        });
    }
    if let Some((cell, &value)) = outputs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(AttributionError::NonFinite {
            cell,
            description: describe(cell, names),
            value,
        });
    }
    let (baseline, other) = (outputs[0], outputs[1]);
    let total = other - baseline;
    let share = |effect: f64| (total != 0.0).then(|| effect / total);
    let changes: Vec<ChangeEffect> = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let apply_alone = outputs[2 + i] - baseline;
            let remove_alone = other - outputs[2 + k + i];
            ChangeEffect {
                name: name.to_string(),
                apply_alone,
                remove_alone,
                share_apply: share(apply_alone),
                share_remove: share(remove_alone),
            }
        })
        .collect();
    let interaction_apply = total - changes.iter().map(|c| c.apply_alone).sum::<f64>();
    let interaction_remove = total - changes.iter().map(|c| c.remove_alone).sum::<f64>();
    Ok(Attribution {
        baseline,
        other,
        total,
        changes,
        interaction_apply,
        interaction_remove,
    })
}

/// The attribution of the changes `names`, evaluating each cell with `model(applied)` where
/// `applied[k]` says whether change `k` is applied (module docs).
pub fn attribute<E, F>(names: &[&str], mut model: F) -> Result<Attribution, AttributionError<E>>
where
    F: FnMut(&[bool]) -> Result<f64, E>,
{
    let outputs = cells(names.len())
        .iter()
        .enumerate()
        .map(|(cell, applied)| {
            model(applied).map_err(|source| AttributionError::Model {
                cell,
                description: describe(cell, names),
                source,
            })
        })
        .collect::<Result<Vec<f64>, _>>()?;
    from_outputs(names, &outputs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn an_additive_model_splits_exactly_with_no_interaction() {
        let a = [2.0, -0.5, 3.5];
        let y0 = 10.0;
        let r = attribute(
            &["vmax", "tau_deact", "f0m"],
            |s: &[bool]| -> Result<f64, Infallible> {
                Ok(y0
                    + s.iter()
                        .zip(a)
                        .filter(|(on, _)| **on)
                        .map(|(_, a)| a)
                        .sum::<f64>())
            },
        )
        .unwrap();
        assert_eq!((r.baseline, r.other), (10.0, 15.0));
        assert!(close(r.total, 5.0));
        for (c, a) in r.changes.iter().zip(a) {
            assert!(close(c.apply_alone, a) && close(c.remove_alone, a), "{c:?}");
            assert!(
                close(c.share_apply.unwrap(), a / 5.0) && close(c.share_remove.unwrap(), a / 5.0)
            );
        }
        let shares: f64 = r.changes.iter().map(|c| c.share_apply.unwrap()).sum();
        assert!(close(shares, 1.0));
        assert!(r.interaction_apply.abs() < 1e-12 && r.interaction_remove.abs() < 1e-12);
        assert_eq!(r.changes[1].name, "tau_deact");
    }

    /// y = x1 x2 + x3 with x1: 1 -> 2, x2: 1 -> 3, x3: 0 -> 1. y(0) = 1, y(all) = 7, D = 6.
    /// Alone: x1 +1, x2 +2, x3 +1 (interaction_apply = 6 - 4 = 2);
    /// removed alone: x1 6 - 4 = 3... y(all \ 1) = 1*3 + 1 = 4 -> 3; y(all \ 2) = 2 + 1 = 3 -> 4;
    /// y(all \ 3) = 6 -> 1 (interaction_remove = 6 - 8 = -2).
    #[test]
    fn an_interacting_model_has_the_known_one_at_a_time_effects_and_remainders() {
        let model = |s: &[bool]| -> Result<f64, Infallible> {
            let x1 = if s[0] { 2.0 } else { 1.0 };
            let x2 = if s[1] { 3.0 } else { 1.0 };
            let x3 = if s[2] { 1.0 } else { 0.0 };
            Ok(x1 * x2 + x3)
        };
        let r = attribute(&["x1", "x2", "x3"], model).unwrap();
        assert_eq!((r.baseline, r.other, r.total), (1.0, 7.0, 6.0));
        let apply: Vec<f64> = r.changes.iter().map(|c| c.apply_alone).collect();
        let remove: Vec<f64> = r.changes.iter().map(|c| c.remove_alone).collect();
        assert_eq!(apply, [1.0, 2.0, 1.0]);
        assert_eq!(remove, [3.0, 4.0, 1.0]);
        assert_eq!((r.interaction_apply, r.interaction_remove), (2.0, -2.0));
        // The additive part x3 is attributed the same from both ends.
        assert_eq!(r.changes[2].share_apply, Some(1.0 / 6.0));
        assert_eq!(r.changes[2].share_remove, Some(1.0 / 6.0));
        assert_eq!(r.changes[1].share_remove, Some(4.0 / 6.0));
    }

    #[test]
    fn cells_list_none_all_each_alone_and_all_but_each() {
        assert_eq!(
            cells(2),
            vec![
                vec![false, false],
                vec![true, true],
                vec![true, false],
                vec![false, true],
                vec![false, true],
                vec![true, false],
            ]
        );
        assert_eq!(cells(0), vec![Vec::<bool>::new(), vec![]]);
    }

    #[test]
    fn no_difference_gives_no_shares_and_bad_outputs_are_typed_errors() {
        let r = from_outputs::<Infallible>(&["a"], &[1.0, 1.0, 1.0, 1.0]).unwrap();
        assert_eq!(r.changes[0].share_apply, None);
        assert_eq!(r.total, 0.0);
        assert_eq!(
            from_outputs::<Infallible>(&["a"], &[1.0, 2.0, 3.0]),
            Err(AttributionError::OutputLength {
                expected: 4,
                got: 3,
                changes: 1
            })
        );
        match from_outputs::<Infallible>(&["a", "b"], &[1.0, 2.0, 3.0, 4.0, 5.0, f64::NAN]) {
            Err(AttributionError::NonFinite {
                cell: 5,
                description,
                ..
            }) => {
                assert_eq!(description, "every change but b");
            }
            other => panic!("{other:?}"),
        }
        let err = attribute(
            &["vmax"],
            |s: &[bool]| if s[0] { Err("step limit") } else { Ok(1.0) },
        )
        .unwrap_err();
        assert_eq!(
            err,
            AttributionError::Model {
                cell: 1,
                description: "other group, every change applied".into(),
                source: "step limit"
            }
        );
    }
}
