//! A bounding volume hierarchy over axis-aligned boxes (the triangles of a mesh), with a
//! nearest-item query and a ray query.
//!
//! Why hand-written: the crates that offer one (`bvh`, `parry3d`, `rstar`) bring an f32 or a
//! nalgebra/glam math stack, or an R-tree tuned for insertions, for what here is ~150 lines
//! built once at set-up. Why a BVH and not a uniform grid: a mesh's triangles can differ in
//! size by orders of magnitude (a fine fillet on a coarse part), which a grid handles poorly,
//! and the nearest-triangle query for a point far outside needs no grid-radius search. The tree
//! splits at the median centroid along the longest axis, so it is balanced (depth about
//! log2(n / LEAF)) whatever the mesh.

use super::v3::V;

/// Items per leaf at most.
const LEAF: usize = 4;

#[derive(Debug, Clone)]
struct Node {
    min: V,
    max: V,
    /// Leaf: first item; inner node: index of the right child (the left one follows the node).
    first: u32,
    /// Items in a leaf; 0 for an inner node.
    count: u32,
}

#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<Node>,
}

/// Squared distance from `x` to the box [min, max] (0 inside).
#[inline]
pub fn box_distance2(min: &V, max: &V, x: &V) -> f64 {
    let mut d2 = 0.0;
    for k in 0..3 {
        let e = (min[k] - x[k]).max(x[k] - max[k]).max(0.0);
        d2 += e * e;
    }
    d2
}

impl Bvh {
    /// Builds the tree over items with the given boxes. Returns it and the order the items
    /// must be stored in: position `k` of the tree holds item `order[k]` of the input.
    pub fn build(boxes: &[(V, V)]) -> (Bvh, Vec<usize>) {
        let mut order: Vec<usize> = (0..boxes.len()).collect();
        let centres: Vec<V> = boxes
            .iter()
            .map(|(a, b)| {
                [
                    0.5 * (a[0] + b[0]),
                    0.5 * (a[1] + b[1]),
                    0.5 * (a[2] + b[2]),
                ]
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * boxes.len() / LEAF + 1);
        if !boxes.is_empty() {
            build_node(&mut nodes, boxes, &centres, &mut order, 0);
        }
        (Bvh { nodes }, order)
    }

    /// The item nearest to `x`: `distance2(i, best)` is the squared distance from `x` to item
    /// `i`, or anything >= `best` (the best so far) when it is not nearer.
    /// Returns (squared distance, item), or (infinity, usize::MAX) for an empty tree.
    pub fn nearest(&self, x: &V, mut distance2: impl FnMut(usize, f64) -> f64) -> (f64, usize) {
        let mut best = (f64::INFINITY, usize::MAX);
        if self.nodes.is_empty() {
            return best;
        }
        // Depth-first, nearer child first, pruning boxes farther than the best so far. Each
        // stack entry carries its box's squared distance. The stack holds at most one pending
        // sibling per level of a balanced tree.
        let mut stack = [(0u32, 0.0f64); 128];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (index, box_d2) = stack[top];
            if box_d2 >= best.0 {
                continue;
            }
            let node = &self.nodes[index as usize];
            if node.count > 0 {
                for i in node.first..node.first + node.count {
                    let d2 = distance2(i as usize, best.0);
                    if d2 < best.0 {
                        best = (d2, i as usize);
                    }
                }
                continue;
            }
            let left = index + 1;
            let right = node.first;
            let dl = self.box_distance2_of(left, x);
            let dr = self.box_distance2_of(right, x);
            let (near, far) = if dl <= dr {
                ((left, dl), (right, dr))
            } else {
                ((right, dr), (left, dl))
            };
            if far.1 < best.0 {
                stack[top] = far;
                top += 1;
            }
            if near.1 < best.0 {
                stack[top] = near;
                top += 1;
            }
        }
        best
    }

    /// Calls `visit(i)` for every item whose leaf box the ray `origin + t dir`, t >= 0, meets;
    /// `inv_dir` is the componentwise inverse of `dir` (no zero components).
    pub fn along_ray(&self, origin: &V, inv_dir: &V, mut visit: impl FnMut(usize)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; 128];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let index = stack[top];
            let node = &self.nodes[index as usize];
            // Slab test (Kay & Kajiya 1986): the ray's parameter intervals inside each pair of
            // planes must overlap.
            let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
            for k in 0..3 {
                let a = (node.min[k] - origin[k]) * inv_dir[k];
                let b = (node.max[k] - origin[k]) * inv_dir[k];
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
            if t0 > t1 {
                continue;
            }
            if node.count > 0 {
                for i in node.first..node.first + node.count {
                    visit(i as usize);
                }
            } else {
                stack[top] = node.first;
                stack[top + 1] = index + 1;
                top += 2;
            }
        }
    }

    fn box_distance2_of(&self, node: u32, x: &V) -> f64 {
        let n = &self.nodes[node as usize];
        box_distance2(&n.min, &n.max, x)
    }
}

/// Builds the subtree over `order[..]` (whose first element sits at position `offset` of the
/// final order) and returns its node index.
fn build_node(
    nodes: &mut Vec<Node>,
    boxes: &[(V, V)],
    centres: &[V],
    order: &mut [usize],
    offset: usize,
) -> u32 {
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    let mut cmin = [f64::INFINITY; 3];
    let mut cmax = [f64::NEG_INFINITY; 3];
    for &i in order.iter() {
        for k in 0..3 {
            min[k] = min[k].min(boxes[i].0[k]);
            max[k] = max[k].max(boxes[i].1[k]);
            cmin[k] = cmin[k].min(centres[i][k]);
            cmax[k] = cmax[k].max(centres[i][k]);
        }
    }
    let index = nodes.len() as u32;
    nodes.push(Node {
        min,
        max,
        first: offset as u32,
        count: order.len() as u32,
    });
    if order.len() <= LEAF {
        return index;
    }
    let axis = (0..3)
        .max_by(|&a, &b| (cmax[a] - cmin[a]).total_cmp(&(cmax[b] - cmin[b])))
        .unwrap_or(0);
    let half = order.len() / 2;
    order.select_nth_unstable_by(half, |&a, &b| centres[a][axis].total_cmp(&centres[b][axis]));
    let (left, right) = order.split_at_mut(half);
    build_node(nodes, boxes, centres, left, offset);
    let r = build_node(nodes, boxes, centres, right, offset + half);
    nodes[index as usize].first = r;
    nodes[index as usize].count = 0;
    index
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_query_agrees_with_brute_force() {
        // Points as degenerate boxes on a scrambled curve.
        let points: Vec<V> = (0..500)
            .map(|i| {
                let t = i as f64 * 0.37;
                [t.sin() * 3.0, (1.7 * t).cos() * 2.0, (0.3 * t).sin()]
            })
            .collect();
        let boxes: Vec<(V, V)> = points.iter().map(|p| (*p, *p)).collect();
        let (bvh, order) = Bvh::build(&boxes);
        let stored: Vec<V> = order.iter().map(|&i| points[i]).collect();
        for j in 0..200 {
            let x = [
                (j as f64 * 0.11).cos() * 4.0,
                (j as f64 * 0.07).sin() * 3.0,
                0.5,
            ];
            let d2 = |p: &V| (0..3).map(|k| (p[k] - x[k]).powi(2)).sum::<f64>();
            let (best, i) = bvh.nearest(&x, |i, _| d2(&stored[i]));
            let brute = points.iter().map(d2).fold(f64::INFINITY, f64::min);
            assert_eq!(best, brute);
            assert_eq!(d2(&stored[i]), brute);
        }
    }
}
