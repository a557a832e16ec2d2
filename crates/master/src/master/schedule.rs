//! What the connections imply for stepping: which outputs feed through to which inputs
//! (from each FMU's ModelStructure), whether that makes an algebraic loop, and the order
//! Gauss-Seidel steps the components in.

use std::collections::{BTreeSet, HashMap};

/// One connection between components, as the scheduler sees it.
#[derive(Clone, Debug)]
pub struct Edge {
    pub from: usize,
    pub from_output: String,
    pub to: usize,
    pub to_input: String,
}

/// Per component: for each input, the outputs that depend on it directly. Keyed by the
/// input so that following a connection costs its own fan-out, not a scan of every
/// output (30,000 outputs took 6.4 s to analyse that way).
pub type Feedthrough = Vec<HashMap<String, Vec<String>>>;

/// The [`Feedthrough`] of one component from its outputs' dependencies.
pub fn feedthrough_by_input<'a>(
    outputs: impl IntoIterator<Item = (&'a str, Vec<&'a str>)>,
) -> HashMap<String, Vec<String>> {
    let mut by_input: HashMap<String, Vec<String>> = HashMap::new();
    for (output, inputs) in outputs {
        for input in inputs {
            by_input
                .entry(input.to_owned())
                .or_default()
                .push(output.to_owned());
        }
    }
    by_input
}

fn feeds<'a>(feedthrough: &'a Feedthrough, component: usize, input: &str) -> &'a [String] {
    feedthrough[component].get(input).map_or(&[], Vec::as_slice)
}

/// A cycle of direct feedthrough through the connections, described as
/// `a.y → b.u → b.z → a.x → …`, or `None`. Such a loop has no explicit solution and a
/// fixed-step master must not quietly break it with a delay. Linear in the connections
/// and their fan-out: one depth-first search over adjacency lists.
pub fn algebraic_loop(
    names: &[String],
    edges: &[Edge],
    feedthrough: &Feedthrough,
) -> Option<String> {
    // Nodes are (component, output); an edge runs from a connected output to every
    // output of the receiving component that depends on the receiving input.
    let mut nodes: Vec<(usize, &str)> = Vec::new();
    let mut ids: HashMap<(usize, &str), usize> = HashMap::new();
    let mut adjacency: Vec<Vec<(usize, &str)>> = Vec::new();
    fn id<'a>(
        nodes: &mut Vec<(usize, &'a str)>,
        adjacency: &mut Vec<Vec<(usize, &'a str)>>,
        ids: &mut HashMap<(usize, &'a str), usize>,
        key: (usize, &'a str),
    ) -> usize {
        *ids.entry(key).or_insert_with(|| {
            nodes.push(key);
            adjacency.push(Vec::new());
            nodes.len() - 1
        })
    }
    for e in edges {
        let downstream = feeds(feedthrough, e.to, &e.to_input);
        if downstream.is_empty() {
            continue;
        }
        let a = id(
            &mut nodes,
            &mut adjacency,
            &mut ids,
            (e.from, e.from_output.as_str()),
        );
        for z in downstream {
            let b = id(&mut nodes, &mut adjacency, &mut ids, (e.to, z.as_str()));
            adjacency[a].push((b, e.to_input.as_str()));
        }
    }
    // Iterative DFS with colours; on a back edge, unwind the stack into the message.
    let mut colour = vec![0u8; nodes.len()];
    for root in 0..nodes.len() {
        if colour[root] != 0 {
            continue;
        }
        // (node, index of the next of its successors to visit)
        let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
        colour[root] = 1;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            if let Some(&(succ, _)) = adjacency[node].get(*next) {
                *next += 1;
                match colour[succ] {
                    0 => {
                        colour[succ] = 1;
                        stack.push((succ, 0));
                    }
                    1 => {
                        let start = stack
                            .iter()
                            .position(|(n, _)| *n == succ)
                            .expect("grey nodes are on the stack");
                        let cycle: Vec<(usize, usize)> =
                            stack[start..].iter().map(|&(n, k)| (n, k - 1)).collect();
                        let mut path: Vec<String> = Vec::new();
                        for (i, &(n, k)) in cycle.iter().enumerate() {
                            let (c, o) = nodes[n];
                            let (to, input) = adjacency[n][k];
                            debug_assert_eq!(to, cycle.get(i + 1).map_or(succ, |&(m, _)| m));
                            path.push(format!(
                                "{}.{} → {}.{}",
                                names[c], o, names[nodes[to].0], input
                            ));
                        }
                        let (c, o) = nodes[succ];
                        path.push(format!("{}.{}", names[c], o));
                        return Some(path.join(" → "));
                    }
                    _ => {}
                }
            } else {
                colour[node] = 2;
                stack.pop();
            }
        }
    }
    None
}

/// The Gauss-Seidel order: a component steps after every component that feeds it, as far
/// as the connections allow. A closed loop (any feedback) has no such order; there the
/// next component is one that no remaining component feeds through directly, with the
/// fewest connections from remaining components, ties in the system file's order. Without
/// an algebraic loop such a component always exists, and the order also serves to
/// propagate initial outputs through feedthrough chains.
///
/// Kahn's algorithm with that key: counts of incoming connections from unplaced
/// components, lowered as components are placed, and an ordered set to pick the least,
/// so `O((components + connections) · log components)` (the scan of every component for
/// every placement took 9.9 s for 2,000).
pub fn gauss_seidel_order(count: usize, edges: &[Edge], feedthrough: &Feedthrough) -> Vec<usize> {
    let mut direct = vec![0usize; count];
    let mut all = vec![0usize; count];
    let mut outgoing: Vec<Vec<(usize, bool)>> = vec![Vec::new(); count];
    for e in edges.iter().filter(|e| e.from != e.to) {
        let is_direct = !feeds(feedthrough, e.to, &e.to_input).is_empty();
        direct[e.to] += is_direct as usize;
        all[e.to] += 1;
        outgoing[e.from].push((e.to, is_direct));
    }
    let mut ready: BTreeSet<(usize, usize, usize)> =
        (0..count).map(|c| (direct[c], all[c], c)).collect();
    let mut placed = vec![false; count];
    let mut order = Vec::with_capacity(count);
    while let Some((_, _, next)) = ready.pop_first() {
        placed[next] = true;
        order.push(next);
        for &(to, is_direct) in &outgoing[next] {
            if placed[to] {
                continue;
            }
            ready.remove(&(direct[to], all[to], to));
            direct[to] -= is_direct as usize;
            all[to] -= 1;
            ready.insert((direct[to], all[to], to));
        }
    }
    order
}

/// One group of the work at a communication point after the step, in dependency order:
/// a component whose outputs feed through from connected inputs gets those inputs again
/// and its outputs are read again; components that feed each other through (a strongly
/// connected component of the feedthrough connections) are solved together.
#[derive(Clone, Debug, PartialEq)]
pub enum SettleGroup {
    Unit(usize),
    /// Components in one strongly connected component, in the system file's order, and
    /// the cycle of direct feedthrough through them, spelled out.
    Loop {
        units: Vec<usize>,
        cycle: String,
    },
    /// Components that feed each other through, but no output depends on itself: passes
    /// over them settle it.
    Chain(Vec<usize>),
}

/// The groups, upstream first: Tarjan's strongly connected components over the
/// connections into inputs that some output follows directly (linear in components and
/// connections). Components no such connection reaches are not listed: their outputs
/// do not change at a communication point.
pub fn settle_groups(
    names: &[String],
    edges: &[Edge],
    feedthrough: &Feedthrough,
) -> Vec<SettleGroup> {
    let count = names.len();
    let mut successors: Vec<Vec<usize>> = vec![Vec::new(); count];
    let mut reached = vec![false; count];
    let mut self_loop = vec![false; count];
    for e in edges {
        if !feeds(feedthrough, e.to, &e.to_input).is_empty() {
            successors[e.from].push(e.to);
            reached[e.to] = true;
            self_loop[e.to] |= e.from == e.to;
        }
    }
    let components = strongly_connected(&successors);
    let mut groups = Vec::new();
    // Tarjan's order is downstream first.
    for mut members in components.into_iter().rev() {
        if members.len() == 1 && !self_loop[members[0]] {
            if reached[members[0]] {
                groups.push(SettleGroup::Unit(members[0]));
            }
            continue;
        }
        members.sort_unstable();
        let inside: Vec<Edge> = edges
            .iter()
            .filter(|e| members.contains(&e.from) && members.contains(&e.to))
            .cloned()
            .collect();
        groups.push(match algebraic_loop(names, &inside, feedthrough) {
            Some(cycle) => SettleGroup::Loop {
                units: members,
                cycle,
            },
            None => SettleGroup::Chain(members),
        });
    }
    groups
}

/// Tarjan's strongly connected components, iteratively (no recursion depth limit), each
/// emitted after every component it reaches.
fn strongly_connected(successors: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let n = successors.len();
    const UNSEEN: usize = usize::MAX;
    let (mut index, mut low) = (vec![UNSEEN; n], vec![0usize; n]);
    let mut on_stack = vec![false; n];
    let (mut stack, mut components) = (Vec::new(), Vec::new());
    let mut next_index = 0;
    for root in 0..n {
        if index[root] != UNSEEN {
            continue;
        }
        let mut work: Vec<(usize, usize)> = vec![(root, 0)];
        while let Some(&mut (v, ref mut k)) = work.last_mut() {
            if *k == 0 && index[v] == UNSEEN {
                index[v] = next_index;
                low[v] = next_index;
                next_index += 1;
                stack.push(v);
                on_stack[v] = true;
            }
            if let Some(&w) = successors[v].get(*k) {
                *k += 1;
                if index[w] == UNSEEN {
                    work.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            work.pop();
            if let Some(&(parent, _)) = work.last() {
                low[parent] = low[parent].min(low[v]);
            }
            if low[v] == index[v] {
                let mut members = Vec::new();
                while let Some(w) = stack.pop() {
                    on_stack[w] = false;
                    members.push(w);
                    if w == v {
                        break;
                    }
                }
                components.push(members);
            }
        }
    }
    components
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(from: usize, o: &str, to: usize, i: &str) -> Edge {
        Edge {
            from,
            from_output: o.into(),
            to,
            to_input: i.into(),
        }
    }

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("c{i}")).collect()
    }

    #[test]
    fn chain_is_ordered_by_its_connections() {
        // c2 → c0 → c1, declared in another order.
        let edges = [edge(2, "y", 0, "u"), edge(0, "y", 1, "u")];
        let ft: Feedthrough = vec![feedthrough_by_input([("y", vec!["u"])]); 3];
        assert_eq!(gauss_seidel_order(3, &edges, &ft), vec![2, 0, 1]);
        assert!(algebraic_loop(&names(3), &edges, &ft).is_none());
    }

    #[test]
    fn feedback_through_a_state_is_no_algebraic_loop() {
        // c0 has direct feedthrough, c1 (an integrator) has none: the loop is fine and c1,
        // whose output is known before it steps, goes first.
        let edges = [edge(0, "y", 1, "u"), edge(1, "y", 0, "u")];
        let ft: Feedthrough = vec![
            feedthrough_by_input([("y", vec!["u"])]),
            feedthrough_by_input([("y", vec![])]),
        ];
        assert!(algebraic_loop(&names(2), &edges, &ft).is_none());
        assert_eq!(gauss_seidel_order(2, &edges, &ft), vec![1, 0]);
    }

    #[test]
    fn feedthrough_cycle_is_reported_with_its_path() {
        let edges = [edge(0, "y", 1, "u"), edge(1, "y", 0, "u")];
        let ft: Feedthrough = vec![feedthrough_by_input([("y", vec!["u"])]); 2];
        let message = algebraic_loop(&names(2), &edges, &ft).expect("a loop");
        assert!(
            message.contains("c0.y → c1.u") && message.contains("c1.y → c0.u"),
            "{message}"
        );
    }

    #[test]
    fn settle_groups_go_upstream_first_and_join_loops() {
        // c0 (no feedthrough) → c1 → c2 ⇄ c3 → c4; c1..c4 feed through.
        let edges = [
            edge(0, "y", 1, "u"),
            edge(1, "y", 2, "u"),
            edge(2, "y", 3, "u"),
            edge(3, "y", 2, "v"),
            edge(3, "y", 4, "u"),
        ];
        let through = feedthrough_by_input([("y", vec!["u", "v"])]);
        let mut ft: Feedthrough = vec![through; 5];
        ft[0] = HashMap::new();
        let groups = settle_groups(&names(5), &edges, &ft);
        assert_eq!(groups.len(), 3, "{groups:?}");
        assert_eq!(groups[0], SettleGroup::Unit(1));
        match &groups[1] {
            SettleGroup::Loop { units, cycle } => {
                assert_eq!(units, &[2, 3]);
                assert!(cycle.contains("c2.y → c3.u"), "{cycle}");
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(groups[2], SettleGroup::Unit(4));
    }

    #[test]
    fn without_feedthrough_nothing_settles() {
        let edges = [edge(0, "y", 1, "u"), edge(1, "y", 0, "u")];
        let ft: Feedthrough = vec![HashMap::new(); 2];
        assert!(settle_groups(&names(2), &edges, &ft).is_empty());
    }

    /// The best of five CPU times of `small` and of `large`, measured in turns so a
    /// burst of load elsewhere hits both alike.
    fn best_of_five(mut small: impl FnMut(), mut large: impl FnMut()) -> (f64, f64) {
        let time = |f: &mut dyn FnMut()| {
            let started = crate::thread_cpu_seconds();
            f();
            crate::thread_cpu_seconds() - started
        };
        (0..5).fold((f64::INFINITY, f64::INFINITY), |(a, b), _| {
            (a.min(time(&mut small)), b.min(time(&mut large)))
        })
    }

    /// `n` components in a ring, each with `outputs` outputs that all feed through from
    /// its one input; the ring is closed by a component without feedthrough, so there is
    /// feedback but no algebraic loop.
    fn ring(n: usize, outputs: usize) -> (Vec<String>, Vec<Edge>, Feedthrough) {
        let names: Vec<String> = (0..n).map(|i| format!("c{i}")).collect();
        let out_names: Vec<String> = (0..outputs).map(|k| format!("y{k}")).collect();
        let through = feedthrough_by_input(out_names.iter().map(|o| (o.as_str(), vec!["u"])));
        let mut ft: Feedthrough = vec![through; n];
        ft[0] = HashMap::new();
        let edges = (0..n)
            .flat_map(|i| (0..outputs).map(move |k| edge(i, &format!("y{k}"), (i + 1) % n, "u")))
            .collect();
        (names, edges, ft)
    }

    /// Scaling, not speed: sixteen times the components (and connections) may cost at
    /// most 100 times as long (caches make large inputs dearer per item). The former
    /// scans were quadratic (256x) and cubic (4096x).
    #[test]
    fn order_and_loop_check_scale_near_linearly() {
        let run = |(names, edges, ft): &(Vec<String>, Vec<Edge>, Feedthrough)| {
            assert!(algebraic_loop(names, edges, ft).is_none());
            assert_eq!(
                gauss_seidel_order(names.len(), edges, ft).len(),
                names.len()
            );
        };
        let (small, large) = (ring(4000, 4), ring(64000, 4));
        let (a, b) = best_of_five(|| run(&small), || run(&large));
        assert!(
            b / a < 100.0,
            "4,000 components: {a:.5} s, 64,000: {b:.5} s ({:.1}x)",
            b / a
        );
        let (names, edges, ft) = ring(2000, 1);
        let order = gauss_seidel_order(2000, &edges, &ft);
        assert_eq!(
            order[..3],
            [0, 1, 2],
            "the component without feedthrough first, then downstream"
        );
        assert!(algebraic_loop(&names, &edges, &ft).is_none());
    }
}
