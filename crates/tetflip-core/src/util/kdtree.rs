//! A k-d tree over a point set: nodes split at the median of their widest axis,
//! each with the bounding box of its points, leaves of at most a given size.
//! The queries live with their users (the tiles' ball and gift-wrap queries,
//! the periodic Voronoi search); this is the shape they share.

use crate::geometry::bounding_box;
use crate::geometry::predicates::Point;

/// The tree: `order` lists point indices so that each node's points are a
/// contiguous range of it; node 0 is the root.
pub(crate) struct KdTree {
    /// Point indices, each node's a contiguous range.
    pub(crate) order: Vec<u32>,
    pub(crate) nodes: Vec<Node>,
    /// Each node's parent (the root's is itself).
    pub(crate) parent: Vec<u32>,
    /// Each point's leaf.
    pub(crate) leaf_of: Vec<u32>,
}

#[derive(Clone, Copy)]
pub(crate) struct Node {
    /// The bounding box of the node's points.
    pub(crate) lo: Point,
    pub(crate) hi: Point,
    /// Its points: `order[start..end]`.
    pub(crate) start: u32,
    pub(crate) end: u32,
    /// The children's node indices (`0`: a leaf).
    pub(crate) kids: [u32; 2],
}

/// Ranges at least this long split on two threads (where the pool has them).
const PARALLEL: usize = 1 << 15;

impl KdTree {
    /// The tree of `points`, leaves of at most `leaf` points (at least one).
    pub(crate) fn new(points: &[Point], leaf: usize) -> KdTree {
        KdTree::with_points(points, leaf).0
    }

    /// [`KdTree::new`], and the points in the tree's order (`order[j]`'s at `j`).
    pub(crate) fn with_points(points: &[Point], leaf: usize) -> (KdTree, Vec<Point>) {
        // The points move with their indices: every node scans its range in order.
        let mut items: Vec<(Point, u32)> = points.iter().enumerate().map(|(i, p)| (*p, i as u32)).collect();
        let nodes = build(&mut items, 0, leaf.max(1));
        let mut parent = vec![0u32; nodes.len()];
        let mut leaf_of = vec![0u32; points.len()];
        for (id, node) in nodes.iter().enumerate() {
            if node.kids[0] == 0 {
                for (_, i) in &items[node.start as usize..node.end as usize] {
                    leaf_of[*i as usize] = id as u32;
                }
            } else {
                for k in node.kids {
                    parent[k as usize] = id as u32;
                }
            }
        }
        let (sorted, order) = items.into_iter().unzip();
        let tree = KdTree {
            order,
            nodes,
            parent,
            leaf_of,
        };
        (tree, sorted)
    }
}

/// The nodes of the subtree of `items` (which start at `start` in the whole
/// order), its root first, children indexed within the subtree; the two halves
/// of a long range in parallel.
fn build(items: &mut [(Point, u32)], start: usize, leaf: usize) -> Vec<Node> {
    if items.len() < PARALLEL {
        let mut nodes = Vec::with_capacity(2 * items.len() / leaf + 1);
        build_into(items, start, leaf, &mut nodes);
        return nodes;
    }
    let (root, mid) = split(items, start);
    let (left, right) = items.split_at_mut(mid);
    let (l, r) = rayon::join(|| build(left, start, leaf), || build(right, start + mid, leaf));
    let mut nodes = Vec::with_capacity(1 + l.len() + r.len());
    let at_r = 1 + l.len() as u32;
    nodes.push(Node {
        kids: [1, at_r],
        ..root
    });
    for (sub, base) in [(l, 1), (r, at_r)] {
        nodes.extend(sub.into_iter().map(|mut n| {
            if n.kids[0] != 0 {
                n.kids = n.kids.map(|k| k + base);
            }
            n
        }));
    }
    nodes
}

/// [`build`] on one thread, appending to `nodes`; the subtree root's index.
fn build_into(items: &mut [(Point, u32)], start: usize, leaf: usize, nodes: &mut Vec<Node>) -> u32 {
    let id = nodes.len() as u32;
    if items.len() <= leaf {
        let (lo, hi) = bounding_box(items.iter().map(|(p, _)| p));
        nodes.push(Node {
            lo,
            hi,
            start: start as u32,
            end: (start + items.len()) as u32,
            kids: [0, 0],
        });
        return id;
    }
    let (root, mid) = split(items, start);
    nodes.push(root);
    let (left, right) = items.split_at_mut(mid);
    let l = build_into(left, start, leaf, nodes);
    let r = build_into(right, start + mid, leaf, nodes);
    nodes[id as usize].kids = [l, r];
    id
}

/// The node of `items` (children not yet set), its points split at the median
/// of its widest axis; where the split is.
fn split(items: &mut [(Point, u32)], start: usize) -> (Node, usize) {
    let (lo, hi) = bounding_box(items.iter().map(|(p, _)| p));
    let axis = (0..3).fold(0, |m, k| if hi[k] - lo[k] > hi[m] - lo[m] { k } else { m });
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |x, y| x.0[axis].total_cmp(&y.0[axis]));
    let node = Node {
        lo,
        hi,
        start: start as u32,
        end: (start + items.len()) as u32,
        kids: [0, 0],
    };
    (node, mid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::rng::Rng;

    #[test]
    fn every_point_in_one_leaf_and_in_its_boxes() {
        let mut rng = Rng::new(5);
        // 70,000 points: the first splits run in parallel.
        for (n, leaf) in [(0usize, 4usize), (1, 4), (37, 4), (1000, 8), (500, 1), (70_000, 8)] {
            let pts: Vec<Point> = (0..n).map(|_| [rng.uniform(), rng.uniform(), 0.25]).collect();
            let t = KdTree::new(&pts, leaf);
            let mut seen = vec![0; n];
            for (id, node) in t.nodes.iter().enumerate() {
                let range = node.start as usize..node.end as usize;
                for &i in &t.order[range.clone()] {
                    let p = &pts[i as usize];
                    assert!((0..3).all(|w| node.lo[w] <= p[w] && p[w] <= node.hi[w]));
                }
                if node.kids[0] == 0 {
                    assert!(range.len() <= leaf);
                    for &i in &t.order[range] {
                        seen[i as usize] += 1;
                        assert_eq!(t.leaf_of[i as usize] as usize, id);
                    }
                } else {
                    let [l, r] = node.kids.map(|k| t.nodes[k as usize]);
                    assert_eq!((l.start, l.end, r.end), (node.start, r.start, node.end));
                    assert_eq!(t.parent[node.kids[0] as usize] as usize, id);
                }
            }
            assert!(seen.iter().all(|&c| c == 1));
            let (u, sorted) = KdTree::with_points(&pts, leaf);
            assert_eq!(u.order, t.order);
            assert!(u.order.iter().zip(&sorted).all(|(&i, p)| pts[i as usize] == *p));
        }
    }
}
