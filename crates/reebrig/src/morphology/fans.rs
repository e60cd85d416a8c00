//! No fans on a templated skeleton: a joint with more than [`MAX_CHILDREN`]
//! children loses its short "extra" branches (subtrees holding none of the
//! template's joints: hair, breasts, straps, a cape's corners left by the
//! generic skeleton), whose vertices then follow that joint.
//!
//! At such a joint, every extra branch shorter than [`SHORT_SHARE`] of its
//! longest branch goes; if more than [`MAX_CHILDREN`] children remain, the
//! shortest extra ones go until [`MAX_CHILDREN`] are left (a branch's
//! length: its longest chain of bones from the joint). The template's own
//! limbs, neck and tail are never removed.

use super::edit::Edit;
use crate::mesh::vec3;

/// A joint keeps at most this many children when some are extras (a hand
/// has five fingers).
const MAX_CHILDREN: usize = 5;

/// At a fan, an extra branch shorter than this fraction of the longest
/// branch there goes.
const SHORT_SHARE: f64 = 0.5;

/// For each joint of `order` (the template's tree from its root, with
/// `parent` per joint; `known[j]` for the template's own joints), the
/// joint it is folded into when its branch was removed from a fan, else
/// `None`.
pub(super) fn fold_fans(
    ed: &Edit,
    known: &[bool],
    order: &[usize],
    parent: &[usize],
) -> Vec<Option<usize>> {
    let n = ed.joints.len();
    let mut children = vec![Vec::new(); n];
    for &x in order {
        if parent[x] != usize::MAX {
            children[parent[x]].push(x);
        }
    }
    // Bottom-up: the longest chain below each joint, and whether its
    // subtree holds a template joint (a named one).
    let mut reach = vec![0.0f64; n];
    let mut named = vec![false; n];
    for &x in order.iter().rev() {
        named[x] |= known.get(x).copied().unwrap_or(false);
        for &c in &children[x] {
            let len = vec3::dist(ed.joints[x].pos, ed.joints[c].pos) + reach[c];
            reach[x] = reach[x].max(len);
            named[x] |= named[c];
        }
    }
    let branch = |x: usize, c: usize| vec3::dist(ed.joints[x].pos, ed.joints[c].pos) + reach[c];
    let mut fold = vec![None; n];
    for &x in order {
        if children[x].len() <= MAX_CHILDREN || fold[x].is_some() {
            continue;
        }
        let longest = children[x]
            .iter()
            .map(|&c| branch(x, c))
            .fold(0.0, f64::max);
        // Extras, shortest first (ties by joint id: deterministic).
        let mut extras: Vec<usize> = children[x].iter().copied().filter(|&c| !named[c]).collect();
        extras.sort_by(|&a, &b| branch(x, a).total_cmp(&branch(x, b)).then(a.cmp(&b)));
        let mut left = children[x].len();
        let mut gone = Vec::new();
        for &c in &extras {
            if branch(x, c) < SHORT_SHARE * longest || left > MAX_CHILDREN {
                gone.push(c);
                left -= 1;
            }
        }
        for c in gone {
            let mut stack = vec![c];
            while let Some(y) = stack.pop() {
                fold[y] = Some(x);
                stack.extend(children[y].iter().copied());
            }
        }
    }
    fold
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::morphology::edit::Ej;
    use crate::skeleton::Side;

    /// A star: joint 0 at the origin with children along +x at the given
    /// lengths, each child known (a template joint) or not.
    fn star(arms: &[(f64, bool)]) -> (Edit, Vec<bool>) {
        let mut joints = vec![Ej::template([0.0; 3], 0.0, "chest", Side::Center)];
        let mut chains = Vec::new();
        let mut known = vec![true];
        for (i, &(len, k)) in arms.iter().enumerate() {
            let angle = i as f64;
            let pos = [len * angle.cos(), len * angle.sin(), 0.0];
            joints.push(Ej {
                name: k.then(|| format!("limb_{i}")),
                ..Ej::template(pos, 0.0, "", Side::Center)
            });
            chains.push(((0, i + 1), vec![0, i + 1]));
            known.push(k);
        }
        (Edit { joints, chains }, known)
    }

    fn folded(arms: &[(f64, bool)]) -> Vec<usize> {
        let (ed, known) = star(arms);
        let (order, parent) = ed.breadth_first(0, None);
        let fold = fold_fans(&ed, &known, &order, &parent);
        assert!(fold[0].is_none());
        (1..=arms.len())
            .filter(|&j| match fold[j] {
                Some(into) => {
                    assert_eq!(into, 0);
                    true
                }
                None => false,
            })
            .collect()
    }

    #[test]
    fn short_extras_of_a_fan_fold_and_known_limbs_stay() {
        // Five known limbs and two short extras: both extras go.
        let arms = [
            (1.0, true),
            (1.0, true),
            (0.9, true),
            (0.2, true),
            (0.1, true),
            (0.2, false),
            (0.3, false),
        ];
        assert_eq!(folded(&arms), vec![6, 7]);
        // Not a fan (five children): nothing goes, however short.
        assert!(folded(&arms[..5]).is_empty());
        assert!(folded(&[(1.0, true), (0.1, false), (0.1, false)]).is_empty());
        // Long extras stay unless more than five children would be left:
        // then the shortest extras go first.
        let long = [
            (1.0, true),
            (0.9, false),
            (0.8, false),
            (0.7, false),
            (0.6, false),
            (0.55, false),
            (0.65, false),
        ];
        // (0.55 then 0.6 go; at five children 0.65 stays.)
        assert_eq!(folded(&long), vec![5, 6]);
    }
}
