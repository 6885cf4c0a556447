//! Rattlers: particles that carry no load in a jammed frictionless bed.
//! A particle needs at least D + 1 load-bearing contacts to be in stable
//! equilibrium (fewer leave it free to move along some direction), so
//! particles with fewer are removed, and their removal is repeated on the
//! contacts that remain until nothing changes (the standard k-core pruning).
//! Their temperature is taken as the mean of their non-rattler neighbours
//! (the candidates within the neighbour margin), or left as it was when
//! they have none; see `assign_temperatures`.

/// `contacts`: load-bearing pairs (m, n); `wall_contacts[i]`: walls touching i.
/// Returns a flag per particle: true for a rattler.
pub fn find(n: usize, dim: usize, contacts: &[(usize, usize)], wall_contacts: &[usize]) -> Vec<bool> {
    let mut deg: Vec<usize> = wall_contacts.to_vec();
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(m, k) in contacts {
        deg[m] += 1;
        deg[k] += 1;
        adj[m].push(k);
        adj[k].push(m);
    }
    let mut rattler = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| deg[i] < dim + 1).collect();
    while let Some(i) = stack.pop() {
        if rattler[i] {
            continue;
        }
        rattler[i] = true;
        for &j in &adj[i] {
            if !rattler[j] {
                deg[j] -= 1;
                if deg[j] < dim + 1 {
                    stack.push(j);
                }
            }
        }
    }
    rattler
}

/// Gives every rattler the mean temperature of its non-rattler candidate
/// neighbours; rattlers with none keep their temperature. Returns how many
/// kept theirs.
pub fn assign_temperatures(rattler: &[bool], neighbours: &[(usize, usize)], temps: &mut [f64]) -> usize {
    let n = rattler.len();
    let (mut sum, mut cnt) = (vec![0.0; n], vec![0usize; n]);
    for &(m, k) in neighbours {
        if rattler[m] && !rattler[k] {
            sum[m] += temps[k];
            cnt[m] += 1;
        }
        if rattler[k] && !rattler[m] {
            sum[k] += temps[m];
            cnt[k] += 1;
        }
    }
    let mut kept = 0;
    for i in 0..n {
        if rattler[i] {
            if cnt[i] > 0 {
                temps[i] = sum[i] / cnt[i] as f64;
            } else {
                kept += 1;
            }
        }
    }
    kept
}

/// Particles joined to a held (non-insulated) wall through contacts with a
/// positive overlap. The others form floating clusters whose steady
/// temperature is undetermined (their heat equations are a singular block),
/// so they are fixed out of the heat solve and keep their temperature.
/// `contacts`: pairs with a positive overlap; `seeds[i]`: i touches a held wall.
pub fn thermally_anchored(n: usize, contacts: &[(usize, usize)], seeds: &[bool]) -> Vec<bool> {
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(m, k) in contacts {
        adj[m].push(k);
        adj[k].push(m);
    }
    let mut on = seeds.to_vec();
    let mut stack: Vec<usize> = (0..n).filter(|&i| seeds[i]).collect();
    while let Some(i) = stack.pop() {
        for &j in &adj[i] {
            if !on[j] {
                on[j] = true;
                stack.push(j);
            }
        }
    }
    on
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pruning_removes_chains_of_underconstrained_particles() {
        // 2D: a triangle 0-1-2 each also touching two walls is rigid; 3 hangs
        // on 2 only; 4 touches 3 and 0: after 3 goes, 4 has one contact left.
        let contacts = [(0, 1), (1, 2), (0, 2), (2, 3), (3, 4), (0, 4)];
        let walls = [1, 1, 1, 0, 0];
        let r = find(5, 2, &contacts, &walls);
        assert_eq!(r, vec![false, false, false, true, true]);
        let mut t = vec![300.0, 310.0, 320.0, 0.0, 0.0];
        let kept = assign_temperatures(&r, &[(2, 3), (3, 4), (0, 4)], &mut t);
        assert_eq!(kept, 0);
        assert_eq!(t[3], 320.0);
        assert_eq!(t[4], 300.0);
    }

    #[test]
    fn floating_clusters_are_not_anchored() {
        // 0-1-2 hangs on a held wall through 0; 3-4 touch each other only
        let a = thermally_anchored(5, &[(0, 1), (1, 2), (3, 4)], &[true, false, false, false, false]);
        assert_eq!(a, vec![true, true, true, false, false]);
    }
}
