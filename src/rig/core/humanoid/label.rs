//! Naming the joints along each chain of a found [`Body`] by position (Unity-style slot
//! assignment), in canonical CMU names.
//!
//! * **Limbs**: the upper, lower and end joints `(i, j, k)` along the main chain maximise
//!   `2·min(U, L) − max(U, L) − 2·bend` for the straight distances `U = i→j` and `L = j→k`
//!   (the two long bones, similar in length; `bend` is how much longer the chain is than
//!   those), with a bonus when an arm's `k` ends the chain or branches (a hand with fingers)
//!   or a leg's chain turns at `k` (the foot). No span may pass through a joint that
//!   branches, and neither `i` nor `j` may branch; leaves named as end sites (`_End`, `Nub`)
//!   are left out. The joint before `i` is the clavicle
//!   (arms) or CMU's `LHipJoint` (legs). A leg's toe is the ankle's child reaching farthest
//!   across up (not the heel), its end likewise. A chain with no such triple scoring above zero names
//!   the upper and lower joints of its longest segment only.
//! * **Spine**: the chest is `Spine1`; of the joints below it, the first is `LowerBack` and the
//!   one nearest mid-torso `Spine` (a single one is `Spine`).
//! * **Head**: the chain's last joint is `Head_End` if it is a leaf at least 0.4 torso lengths
//!   from its parent (the top of the skull; a name saying head or end decides instead), and
//!   `Head` is the joint before; the joints
//!   between the chest and the head are `Neck` and `Neck1`.
//! * **Tie-breaks by name**: a chest named as a neck (3ds Max Biped hangs the clavicles from
//!   `Bip01 Neck`) is `Neck`, and the spine shifts down one slot; legs hanging from a joint
//!   named as a spine whose parent is named as the pelvis (Biped's `Bip01 Spine` under
//!   `Bip01 Pelvis`) make the parent `Hips` and the joint `LowerBack`.

use glam::Vec3;

use super::names::{Hint, Part};
use super::structure::{Body, Tree};

/// Positions along a limb chain.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Limb {
    pub before: Option<usize>,
    pub upper: Option<usize>,
    pub lower: Option<usize>,
    pub end: Option<usize>,
    pub toe: Option<usize>,
    pub toe_end: Option<usize>,
}

/// Labels a limb chain; `leg` adds the foot-turn bonus and toes (`up` tells toes from heels).
pub(super) fn limb(tree: &Tree, chain: &[usize], leg: bool, up: Vec3, hints: &[Hint]) -> Limb {
    // End sites ("LeftWrist_End", "Toe0Nub") mark where a bone ends; they are not joints.
    let end_site = |j: usize| {
        tree.children[j].is_empty() && matches!(hints[j].part, Some(Part::Helper | Part::HeadEnd))
    };
    let mut chain = chain;
    while let Some((&last, rest)) = chain.split_last() {
        if !(end_site(last) && rest.len() >= 2) {
            break;
        }
        chain = rest;
    }
    let n = chain.len();
    let at = |t: usize| tree.at[chain[t]];
    let path = |a: usize, b: usize| (a + 1..=b).map(|t| at(t).distance(at(t - 1))).sum::<f32>();
    let branches = |t: usize| tree.branches(chain[t]);
    let clear = |a: usize, b: usize| (a + 1..b).all(|t| !branches(t));
    let score = |i: usize, j: usize, k: usize| {
        let (u, l) = (at(j).distance(at(i)), at(k).distance(at(j)));
        let bent = (path(i, j) - u) + (path(j, k) - l);
        let turns = k + 1 < n && (at(k) - at(k - 1)).angle_between(at(k + 1) - at(k)) > 0.8;
        let ends = k + 1 == n || branches(k);
        let bonus = if (leg && turns) || (!leg && ends) {
            0.2 * l
        } else {
            0.0
        };
        2.0 * u.min(l) - u.max(l) - 2.0 * bent + bonus
    };
    let mut best: Option<(f32, usize, usize, usize)> = None;
    for i in (0..n).take_while(|&i| !branches(i)) {
        for j in (i + 1..n).take_while(|&j| !branches(j) && clear(i, j)) {
            for k in (j + 1..n).take_while(|&k| clear(j, k)) {
                let s = score(i, j, k);
                if best.is_none_or(|(b, ..)| s > b) {
                    best = Some((s, i, j, k));
                }
            }
        }
    }
    let Some((_, i, j, k)) = best.filter(|&(score, ..)| score > 0.0) else {
        return two_joints(tree, chain);
    };
    let (toe, toe_end) = match leg.then(|| toward_toes(tree, chain[k], up)).flatten() {
        Some(tip) if end_site(tip) => (None, Some(tip)),
        Some(toe) => (Some(toe), toward_toes(tree, toe, up)),
        None => (None, None),
    };
    Limb {
        before: i.checked_sub(1).map(|b| chain[b]),
        upper: Some(chain[i]),
        lower: Some(chain[j]),
        end: Some(chain[k]),
        toe,
        toe_end,
    }
}

/// The child of `joint` whose subtree reaches farthest across `up` (toes, not the heel).
fn toward_toes(tree: &Tree, joint: usize, up: Vec3) -> Option<usize> {
    let from = tree.at[joint];
    let across = |j: usize| {
        tree.subtree(j)
            .iter()
            .map(|&d| {
                let v = tree.at[d] - from;
                (v - up * v.dot(up)).length()
            })
            .fold(0.0, f32::max)
    };
    tree.children[joint]
        .iter()
        .copied()
        .max_by(|&a, &b| across(a).total_cmp(&across(b)))
}

/// The longest single segment between two non-branching joints, as upper and lower joints.
fn two_joints(tree: &Tree, chain: &[usize]) -> Limb {
    let best = (1..chain.len())
        .filter(|&t| !tree.branches(chain[t - 1]))
        .max_by(|&a, &b| {
            let len = |t: usize| tree.at[chain[t]].distance(tree.at[chain[t - 1]]);
            len(a).total_cmp(&len(b))
        });
    best.map_or_else(Limb::default, |t| Limb {
        before: t.checked_sub(2).map(|b| chain[b]),
        upper: Some(chain[t - 1]),
        lower: Some(chain[t]),
        ..Limb::default()
    })
}

/// Canonical names of the torso: `(joint, name)` for hips, spine, neck and head.
pub(super) fn torso(tree: &Tree, body: &Body, hints: &[Hint]) -> Vec<(usize, &'static str)> {
    let pelvis = tree.skeleton.parent(body.hips).filter(|&p| {
        hints[body.hips].part == Some(Part::Spine) && hints[p].part == Some(Part::Hips)
    });
    let mut out = match pelvis {
        Some(p) => vec![(p, "Hips"), (body.hips, "LowerBack")],
        None => vec![(body.hips, "Hips")],
    };
    let mut spine = body.spine.clone();
    let mut neck: Vec<usize> = Vec::new();
    let chest_is_neck = hints[body.chest].part == Some(Part::Neck) && spine.len() >= 2;
    if chest_is_neck {
        neck.push(body.chest);
        spine.pop();
    }
    let (&chest, below) = spine.split_last().unwrap_or((&body.chest, &[]));
    out.push((chest, "Spine1"));
    match below {
        [] => {}
        [one] => out.push((*one, "Spine")),
        _ if pelvis.is_some() => out.extend(nearest_mid(tree, body, below).map(|j| (j, "Spine"))),
        [first, ..] => {
            out.push((*first, "LowerBack"));
            out.extend(nearest_mid(tree, body, &below[1..]).map(|j| (j, "Spine")));
        }
    }
    let head = head_chain(tree, body, hints);
    neck.extend(head.neck);
    out.extend(neck.iter().zip(["Neck", "Neck1"]).map(|(&j, n)| (j, n)));
    out.extend(head.head.map(|j| (j, "Head")));
    out.extend(head.end.map(|j| (j, "Head_End")));
    out
}

/// The joint of `joints` nearest the middle of the torso in height.
fn nearest_mid(tree: &Tree, body: &Body, joints: &[usize]) -> Option<usize> {
    let mid = tree.at[body.hips] + body.up * (body.torso / 2.0);
    let off = |j: usize| (tree.at[j] - mid).dot(body.up).abs();
    joints
        .iter()
        .copied()
        .min_by(|&a, &b| off(a).total_cmp(&off(b)))
}

struct HeadChain {
    neck: Vec<usize>,
    head: Option<usize>,
    end: Option<usize>,
}

fn head_chain(tree: &Tree, body: &Body, hints: &[Hint]) -> HeadChain {
    let chain = &body.head;
    let Some((&last, rest)) = chain.split_last() else {
        return HeadChain {
            neck: Vec::new(),
            head: None,
            end: None,
        };
    };
    let parent_at = rest.last().map_or(tree.at[body.chest], |&p| tree.at[p]);
    let named_head = hints[last].part == Some(Part::Head);
    let named_end = matches!(hints[last].part, Some(Part::HeadEnd | Part::Helper));
    let skull_top = tree.children[last].is_empty()
        && !rest.is_empty()
        && !named_head
        && (named_end || tree.at[last].distance(parent_at) >= 0.4 * body.torso);
    let (head, neck, end) = if skull_top {
        let (&head, neck) = rest.split_last().unwrap_or((&last, &[]));
        (head, neck, Some(last))
    } else {
        (last, rest, None)
    };
    HeadChain {
        neck: neck.to_vec(),
        head: Some(head),
        end,
    }
}

/// Canonical names of a limb on `left` or right, arm or leg.
pub(super) fn limb_names(limb: &Limb, arm: bool, left: bool) -> Vec<(usize, &'static str)> {
    let names: [&'static str; 6] = match (arm, left) {
        (true, true) => ["LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "", ""],
        (true, false) => [
            "RightShoulder",
            "RightArm",
            "RightForeArm",
            "RightHand",
            "",
            "",
        ],
        (false, true) => [
            "LHipJoint",
            "LeftUpLeg",
            "LeftLeg",
            "LeftFoot",
            "LeftToeBase",
            "LeftToeBase_End",
        ],
        (false, false) => [
            "RHipJoint",
            "RightUpLeg",
            "RightLeg",
            "RightFoot",
            "RightToeBase",
            "RightToeBase_End",
        ],
    };
    [
        limb.before,
        limb.upper,
        limb.lower,
        limb.end,
        limb.toe,
        limb.toe_end,
    ]
    .into_iter()
    .zip(names)
    .filter_map(|(j, n)| Some((j?, n)).filter(|_| !n.is_empty()))
    .collect()
}

/// The ankle → toe pairs of labelled legs.
pub(super) fn toes(legs: &[Limb]) -> Vec<(usize, usize)> {
    legs.iter().filter_map(|l| Some((l.end?, l.toe?))).collect()
}

/// The part a canonical name stands for (to compare with name hints).
pub(super) fn part_of(canonical: &str) -> Option<Part> {
    let c = canonical
        .trim_start_matches("Left")
        .trim_start_matches("Right");
    Some(match c {
        "Hips" => Part::Hips,
        "LowerBack" | "Spine" | "Spine1" => Part::Spine,
        "Neck" | "Neck1" => Part::Neck,
        "Head" => Part::Head,
        "Head_End" => Part::HeadEnd,
        "Shoulder" => Part::Clavicle,
        "Arm" => Part::UpperArm,
        "ForeArm" => Part::ForeArm,
        "Hand" => Part::Hand,
        "LHipJoint" | "RHipJoint" => Part::HipJoint,
        "UpLeg" => Part::UpperLeg,
        "Leg" => Part::LowerLeg,
        "Foot" => Part::Foot,
        "ToeBase" => Part::Toe,
        _ => return None,
    })
}

/// Unit vector helper: `a × b` normalised, or `fallback`.
pub(super) fn cross_or(a: Vec3, b: Vec3, fallback: Vec3) -> Vec3 {
    a.cross(b).try_normalize().unwrap_or(fallback)
}
