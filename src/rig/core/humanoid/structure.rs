//! Finding the humanoid in a skeleton's shape: hips, chest, spine, head, two legs, two arms.
//!
//! Steps (all on the rest pose, in model space):
//! 1. **Mirrored pairs**: at every joint, pairs of child branches whose main chains (each step
//!    to the child reaching farthest) have the same distances from the joint, joint by joint,
//!    within 15 %, at least two joints long and reaching at least a sixth of the skeleton
//!    (the four most symmetric per joint, the 32 farthest reaching in all).
//! 2. **Hips and chest**: a pair at joint `H` (legs) and a pair at a descendant `C` (arms) on
//!    a third branch of `H`. Up is `H → C`; the body must stand: up within 45° of model +Y
//!    and the legs reaching down (from their first joint to their far end, over 135° from
//!    up), which rejects
//!    four-legged and lying rigs. The best such combination by symmetry and
//!    reach wins; a chest with a further branch reaching above it (the head) scores higher.
//! 3. **Head chain**: from `C`, the branch reaching highest, followed upwards up to the first
//!    joint that branches (eyes, jaw, hair hang from the head).
//! 4. **Facing and sides**: forward is the mean toe direction (ankle → next joint, across up),
//!    else model +Z; left is `up × forward`, and the chain lying further left is the left one.

use glam::Vec3;

use super::super::skeleton::Skeleton;

/// A skeleton's rest positions and child lists.
pub(super) struct Tree<'a> {
    pub skeleton: &'a Skeleton,
    pub at: Vec<Vec3>,
    pub children: Vec<Vec<usize>>,
    /// Diagonal of the joints' bounding box.
    pub size: f32,
}

impl<'a> Tree<'a> {
    pub fn new(skeleton: &'a Skeleton) -> Self {
        let at = skeleton.model_positions(&skeleton.rest_pose());
        let mut children = vec![Vec::new(); skeleton.len()];
        for j in 0..skeleton.len() {
            if let Some(p) = skeleton.parent(j) {
                children[p].push(j);
            }
        }
        let (lo, hi) = at.iter().fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let size = if at.is_empty() {
            0.0
        } else {
            (hi - lo).length()
        };
        Self {
            skeleton,
            at,
            children,
            size,
        }
    }

    /// Joints of the subtree of `joint` (itself first).
    pub fn subtree(&self, joint: usize) -> Vec<usize> {
        let mut out = vec![joint];
        let mut i = 0;
        while i < out.len() {
            out.extend(self.children[out[i]].iter().copied());
            i += 1;
        }
        out
    }

    /// The farthest any joint of `joint`'s subtree lies from `from`.
    fn reach(&self, joint: usize, from: Vec3) -> f32 {
        self.subtree(joint)
            .iter()
            .map(|&j| self.at[j].distance(from))
            .fold(0.0, f32::max)
    }

    /// The main chain from `start`: each step to the child whose subtree reaches farthest
    /// from `from`.
    pub fn main_chain(&self, start: usize, from: Vec3) -> Vec<usize> {
        let mut chain = vec![start];
        let mut cur = start;
        while let Some(&next) = self.children[cur]
            .iter()
            .max_by(|&&a, &&b| self.reach(a, from).total_cmp(&self.reach(b, from)))
        {
            chain.push(next);
            cur = next;
        }
        chain
    }

    /// True when a joint carries two or more branches that go on (a hand with fingers);
    /// a twist leaf beside the main child does not count.
    pub fn branches(&self, joint: usize) -> bool {
        let kids = &self.children[joint];
        kids.len() >= 3
            || kids
                .iter()
                .filter(|&&c| !self.children[c].is_empty())
                .count()
                >= 2
    }
}

/// Two mirrored branches of one joint.
#[derive(Debug, Clone)]
pub(super) struct Pair {
    pub joint: usize,
    pub chains: [Vec<usize>; 2],
    /// 1 for identical distance profiles, falling to 0 at the 15 % tolerance.
    pub symmetry: f32,
    /// Mean reach of the two branches.
    pub reach: f32,
}

/// The humanoid's parts (indices into the skeleton); limbs are `[left, right]`.
#[derive(Debug, Clone)]
pub(super) struct Body {
    pub hips: usize,
    pub chest: usize,
    /// From the hips (excluded) to the chest (included).
    pub spine: Vec<usize>,
    /// From the chest (excluded) upwards.
    pub head: Vec<usize>,
    pub legs: [Vec<usize>; 2],
    pub arms: [Vec<usize>; 2],
    pub up: Vec3,
    /// Hips → chest distance.
    pub torso: f32,
    /// Mean symmetry of the two pairs.
    pub symmetry: f32,
}

/// Mirrored pairs kept per joint (the most symmetric), and in all (the farthest reaching):
/// limbs are the longest mirrored branches, and the bound keeps hair, fingers and generated
/// trees from making the search quadratic in them.
const PAIRS_PER_JOINT: usize = 4;
const PAIRS: usize = 32;

/// Skeletons with more joints are not searched for a body (a humanoid rig has hundreds).
pub const MAX_JOINTS: usize = 4096;

/// The mirrored pairs of branches (see [`PAIRS`]).
fn pairs(tree: &Tree) -> Vec<Pair> {
    let min_reach = tree.size / 6.0;
    let mut out = Vec::new();
    for joint in (0..tree.at.len()).filter(|&j| tree.children[j].len() >= 2) {
        let from = tree.at[joint];
        let branches: Vec<(Vec<usize>, f32)> = tree.children[joint]
            .iter()
            .map(|&c| (tree.main_chain(c, from), tree.reach(c, from)))
            .filter(|(chain, reach)| chain.len() >= 2 && *reach >= min_reach)
            .collect();
        let mut here = Vec::new();
        for a in 0..branches.len() {
            for b in a + 1..branches.len() {
                let (ca, ra) = &branches[a];
                let (cb, rb) = &branches[b];
                if let Some(symmetry) = mirrored(tree, from, ca, cb) {
                    here.push(Pair {
                        joint,
                        chains: [ca.clone(), cb.clone()],
                        symmetry,
                        reach: (ra + rb) / 2.0,
                    });
                }
            }
        }
        here.sort_by(|a, b| b.symmetry.total_cmp(&a.symmetry));
        here.truncate(PAIRS_PER_JOINT);
        out.extend(here);
    }
    out.sort_by(|a, b| b.reach.total_cmp(&a.reach));
    out.truncate(PAIRS);
    out
}

/// The symmetry of two chains by their joints' distances from `from`, if within 15 %.
fn mirrored(tree: &Tree, from: Vec3, a: &[usize], b: &[usize]) -> Option<f32> {
    let n = a.len().min(b.len()).min(5);
    let slack = 0.01 * tree.size;
    let mut worst = 0.0f32;
    for t in 0..n {
        let (da, db) = (tree.at[a[t]].distance(from), tree.at[b[t]].distance(from));
        let off = ((da - db).abs() - slack).max(0.0) / da.max(db).max(slack);
        worst = worst.max(off);
    }
    (worst <= 0.15).then(|| 1.0 - worst / 0.15)
}

/// Why a skeleton is not read as a humanoid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NotHumanoid {
    /// Too few joints (under 5) or all in one place.
    #[error("{0} joints, too few or all in one place: no body to read")]
    Degenerate(usize),
    /// More joints than a humanoid rig has (over `humanoid::MAX_JOINTS`, 4,096).
    #[error("{0} joints, more than the {MAX_JOINTS} searched for a body")]
    TooMany(usize),
    /// No mirrored limbs at all.
    #[error("no pair of mirrored limb chains (legs or arms) among {0} joints")]
    NoLimbs(usize),
    /// One pair but no second pair on another branch of it.
    #[error(
        "one pair of mirrored limbs (at {0:?}) but no second pair (arms above legs) on a third branch"
    )]
    OnePair(String),
    /// A body that does not stand: a four-legged or lying rig.
    #[error(
        "the body found (legs at {hips:?}, arms at {chest:?}) does not stand: its spine points {spine_deg:.0}° from +Y and its legs {legs_deg:.0}° from the spine, where a standing humanoid's are under 45° and over 135°; a four-legged rig, or a humanoid lying down (turn it upright first)"
    )]
    NotUpright {
        /// The joint carrying the hind limbs.
        hips: String,
        /// The joint carrying the front limbs.
        chest: String,
        /// Angle between the spine and model +Y, degrees.
        spine_deg: f32,
        /// Angle between the spine and the legs, degrees.
        legs_deg: f32,
    },
}

/// Finds the humanoid body in `tree`.
pub(super) fn find(tree: &Tree) -> Result<Body, NotHumanoid> {
    let n = tree.at.len();
    if n > MAX_JOINTS {
        return Err(NotHumanoid::TooMany(n));
    }
    if n < 5 || tree.size <= f32::EPSILON {
        return Err(NotHumanoid::Degenerate(n));
    }
    let pairs = pairs(tree);
    let name = |j: usize| tree.skeleton.joints()[j].name.clone();
    let mut best: Option<(f32, &Pair, &Pair)> = None;
    let mut rejected: Option<NotHumanoid> = None;
    for legs in &pairs {
        for arms in &pairs {
            let (h, c) = (legs.joint, arms.joint);
            if h == c || !tree.skeleton.is_ancestor(h, c) || inside(tree, legs, c) {
                continue;
            }
            let spine = tree.at[c] - tree.at[h];
            if spine.length() < 0.05 * tree.size {
                continue;
            }
            let up = spine.normalize();
            let legs_deg = legs
                .chains
                .iter()
                .map(|chain| {
                    far_end(tree, chain, tree.at[chain[0]])
                        .angle_between(up)
                        .to_degrees()
                })
                .fold(180.0f32, f32::min);
            let spine_deg = up.angle_between(Vec3::Y).to_degrees();
            if legs_deg < 135.0 || spine_deg > 45.0 {
                rejected.get_or_insert(NotHumanoid::NotUpright {
                    hips: name(h),
                    chest: name(c),
                    spine_deg,
                    legs_deg,
                });
                continue;
            }
            let head = head_start(tree, arms, up).is_some_and(|j| {
                (tree.reach_up(j, up) - tree.at[c].dot(up)) > 0.05 * spine.length()
            });
            let score = legs.symmetry
                + arms.symmetry
                + (legs.reach + arms.reach) / tree.size
                + if head { 0.5 } else { 0.0 };
            if best.is_none_or(|(s, _, _)| score > s) {
                best = Some((score, legs, arms));
            }
        }
    }
    let Some((_, legs, arms)) = best else {
        return Err(rejected.unwrap_or_else(|| match pairs.first() {
            Some(p) => NotHumanoid::OnePair(name(p.joint)),
            None => NotHumanoid::NoLimbs(n),
        }));
    };
    Ok(body(tree, legs, arms))
}

impl Tree<'_> {
    /// The highest point of `joint`'s subtree along `up`.
    fn reach_up(&self, joint: usize, up: Vec3) -> f32 {
        self.subtree(joint)
            .iter()
            .map(|&j| self.at[j].dot(up))
            .fold(f32::MIN, f32::max)
    }
}

/// True when `joint` lies in one of the pair's branches.
fn inside(tree: &Tree, pair: &Pair, joint: usize) -> bool {
    pair.chains
        .iter()
        .any(|chain| tree.skeleton.is_ancestor(chain[0], joint))
}

/// The direction from `from` to the chain's joint farthest from it.
fn far_end(tree: &Tree, chain: &[usize], from: Vec3) -> Vec3 {
    chain
        .iter()
        .map(|&j| tree.at[j] - from)
        .max_by(|a, b| a.length().total_cmp(&b.length()))
        .unwrap_or(Vec3::ZERO)
}

/// The chest's child (not an arm) whose subtree reaches highest.
fn head_start(tree: &Tree, arms: &Pair, up: Vec3) -> Option<usize> {
    tree.children[arms.joint]
        .iter()
        .copied()
        .filter(|&c| arms.chains.iter().all(|chain| chain[0] != c))
        .max_by(|&a, &b| tree.reach_up(a, up).total_cmp(&tree.reach_up(b, up)))
}

/// The body around the chosen pairs.
fn body(tree: &Tree, legs: &Pair, arms: &Pair) -> Body {
    let (h, c) = (legs.joint, arms.joint);
    let up = (tree.at[c] - tree.at[h]).normalize();
    let spine = tree.skeleton.chain(h, c).unwrap_or_default()[1..].to_vec();
    let mut head = Vec::new();
    let mut next = head_start(tree, arms, up);
    while let Some(j) = next {
        head.push(j);
        if tree.branches(j) {
            break; // eyes, jaw, hair: this is the head
        }
        next = tree.children[j]
            .iter()
            .copied()
            .max_by(|&a, &b| tree.reach_up(a, up).total_cmp(&tree.reach_up(b, up)));
    }
    Body {
        hips: h,
        chest: c,
        spine,
        head,
        legs: legs.chains.clone(),
        arms: arms.chains.clone(),
        up,
        torso: tree.at[c].distance(tree.at[h]),
        symmetry: (legs.symmetry + arms.symmetry) / 2.0,
    }
}

/// The character's forward direction: the mean of the toe directions (ankle → toe, across
/// `up`) when they agree, else model +Z across `up`.
pub(super) fn forward(tree: &Tree, up: Vec3, toes: &[(usize, usize)]) -> Vec3 {
    let across = |v: Vec3| v - up * v.dot(up);
    let sum: Vec3 = toes
        .iter()
        .map(|&(ankle, toe)| across(tree.at[toe] - tree.at[ankle]).normalize_or_zero())
        .sum();
    if sum.length() > 1.0 {
        return sum.normalize();
    }
    across(Vec3::Z).try_normalize().unwrap_or(Vec3::Y)
}

/// Orders two limb chains `[left, right]` by their mean position along `left`.
pub(super) fn by_side(tree: &Tree, chains: [Vec<usize>; 2], left: Vec3) -> [Vec<usize>; 2] {
    let lateral = |chain: &[usize]| {
        chain.iter().map(|&j| tree.at[j].dot(left)).sum::<f32>() / chain.len().max(1) as f32
    };
    let [a, b] = chains;
    if lateral(&a) >= lateral(&b) {
        [a, b]
    } else {
        [b, a]
    }
}
