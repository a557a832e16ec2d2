//! What the connections imply for stepping: which outputs feed through to which inputs
//! (from each FMU's ModelStructure), whether that makes an algebraic loop, and the order
//! Gauss-Seidel steps the components in.

/// One connection between components, as the scheduler sees it.
#[derive(Clone, Debug)]
pub struct Edge {
    pub from: usize,
    pub from_output: String,
    pub to: usize,
    pub to_input: String,
}

/// Per component: for each of its outputs, the inputs it depends on directly.
pub type Feedthrough = Vec<Vec<(String, Vec<String>)>>;

fn feeds<'a>(feedthrough: &'a Feedthrough, component: usize, input: &'a str) -> impl Iterator<Item = &'a str> {
    feedthrough[component].iter().filter(move |(_, inputs)| inputs.iter().any(|i| i == input)).map(|(o, _)| o.as_str())
}

/// A cycle of direct feedthrough through the connections, described as
/// `a.y → b.u → b.z → a.x → …`, or `None`. Such a loop has no explicit solution and a
/// fixed-step master must not quietly break it with a delay.
pub fn algebraic_loop(names: &[String], edges: &[Edge], feedthrough: &Feedthrough) -> Option<String> {
    // Nodes are (component, output); an edge runs from a connected output to every
    // output of the receiving component that depends on the receiving input.
    let mut nodes: Vec<(usize, String)> = Vec::new();
    let index = |nodes: &mut Vec<(usize, String)>, c: usize, o: &str| -> usize {
        if let Some(i) = nodes.iter().position(|(nc, no)| *nc == c && no == o) {
            i
        } else {
            nodes.push((c, o.to_owned()));
            nodes.len() - 1
        }
    };
    let mut adjacency: Vec<Vec<(usize, String)>> = Vec::new();
    for e in edges {
        let a = index(&mut nodes, e.from, &e.from_output);
        for z in feeds(feedthrough, e.to, &e.to_input).map(str::to_owned).collect::<Vec<_>>() {
            let b = index(&mut nodes, e.to, &z);
            adjacency.resize(nodes.len(), Vec::new());
            adjacency[a].push((b, e.to_input.clone()));
        }
    }
    adjacency.resize(nodes.len(), Vec::new());
    // Iterative DFS with colours; on a back edge, unwind the stack into the message.
    let mut colour = vec![0u8; nodes.len()];
    for root in 0..nodes.len() {
        if colour[root] != 0 {
            continue;
        }
        let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
        colour[root] = 1;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            if let Some((succ, _)) = adjacency[node].get(*next).cloned() {
                *next += 1;
                match colour[succ] {
                    0 => {
                        colour[succ] = 1;
                        stack.push((succ, 0));
                    }
                    1 => {
                        let start = stack.iter().position(|(n, _)| *n == succ).unwrap();
                        let mut path: Vec<String> = Vec::new();
                        let cycle: Vec<usize> = stack[start..].iter().map(|(n, _)| *n).chain([succ]).collect();
                        for pair in cycle.windows(2) {
                            let (c, o) = &nodes[pair[0]];
                            let input = &adjacency[pair[0]].iter().find(|(s, _)| *s == pair[1]).unwrap().1;
                            let (c2, _) = &nodes[pair[1]];
                            path.push(format!("{}.{} → {}.{}", names[*c], o, names[*c2], input));
                        }
                        let (c, o) = &nodes[succ];
                        path.push(format!("{}.{}", names[*c], o));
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
pub fn gauss_seidel_order(count: usize, edges: &[Edge], feedthrough: &Feedthrough) -> Vec<usize> {
    let mut placed = vec![false; count];
    let mut order = Vec::with_capacity(count);
    while order.len() < count {
        let incoming = |c: usize, direct_only: bool| {
            edges
                .iter()
                .filter(|e| e.to == c && e.from != c && !placed[e.from])
                .filter(|e| !direct_only || feeds(feedthrough, e.to, &e.to_input).next().is_some())
                .count()
        };
        let next = (0..count)
            .filter(|&c| !placed[c])
            .min_by_key(|&c| (incoming(c, true), incoming(c, false), c))
            .expect("a component is left");
        placed[next] = true;
        order.push(next);
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge(from: usize, o: &str, to: usize, i: &str) -> Edge {
        Edge { from, from_output: o.into(), to, to_input: i.into() }
    }

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("c{i}")).collect()
    }

    #[test]
    fn chain_is_ordered_by_its_connections() {
        // c2 → c0 → c1, declared in another order.
        let edges = [edge(2, "y", 0, "u"), edge(0, "y", 1, "u")];
        let ft: Feedthrough = vec![vec![("y".into(), vec!["u".into()])]; 3];
        assert_eq!(gauss_seidel_order(3, &edges, &ft), vec![2, 0, 1]);
        assert!(algebraic_loop(&names(3), &edges, &ft).is_none());
    }

    #[test]
    fn feedback_through_a_state_is_no_algebraic_loop() {
        // c0 has direct feedthrough, c1 (an integrator) has none: the loop is fine and c1,
        // whose output is known before it steps, goes first.
        let edges = [edge(0, "y", 1, "u"), edge(1, "y", 0, "u")];
        let ft: Feedthrough = vec![vec![("y".into(), vec!["u".into()])], vec![("y".into(), vec![])]];
        assert!(algebraic_loop(&names(2), &edges, &ft).is_none());
        assert_eq!(gauss_seidel_order(2, &edges, &ft), vec![1, 0]);
    }

    #[test]
    fn feedthrough_cycle_is_reported_with_its_path() {
        let edges = [edge(0, "y", 1, "u"), edge(1, "y", 0, "u")];
        let ft: Feedthrough = vec![vec![("y".into(), vec!["u".into()])]; 2];
        let message = algebraic_loop(&names(2), &edges, &ft).expect("a loop");
        assert!(message.contains("c0.y → c1.u") && message.contains("c1.y → c0.u"), "{message}");
    }
}
