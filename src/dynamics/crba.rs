//! The joint-space mass matrix by the composite-rigid-body algorithm (Featherstone 2008,
//! Table 6.2).

use super::data::{check_input, Data};
use super::error::DynamicsError;
use super::tree::Tree;
use nalgebra::DMatrix;

/// The joint-space mass matrix `M(q)` at positions `q` (rad or m): symmetric positive
/// semi-definite, entries in kg·m² (revolute-revolute), kg·m (mixed) or kg (prismatic-prismatic).
/// Writes and returns `data.mass_matrix` with both triangles filled.
///
/// Backward pass with composite inertias `Iᶜᵢ = Iᵢ + Σ_children Xⱼ* Iᶜⱼ Xⱼ⁻¹`;
/// `F = Iᶜᵢ Sᵢ`, `M_ii = Sᵢᵀ F`, and for each ancestor joint k of i: `F ← X* F`, `M_ik = S_kᵀ F`.
pub fn crba<'d>(
    tree: &Tree,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d DMatrix<f64>, DynamicsError> {
    data.check(tree)?;
    check_input(tree, "q", q)?;
    let nq = q.len();
    // Coordinates on different branches do not couple: their entries stay zero.
    data.mass_matrix.fill(0.0);
    for (i, b) in tree.segments.iter().enumerate().skip(1) {
        let qi = if b.coordinate < nq {
            q[b.coordinate]
        } else {
            0.0
        };
        data.segment_transform[i] = b.joint_transform(qi);
        data.articulated[i] = b.inertia;
    }
    for (i, b) in tree.segments.iter().enumerate().skip(1).rev() {
        let ci = b.coordinate;
        if ci < nq {
            let mut f = b.inertia_times_axis(&data.articulated[i]);
            data.mass_matrix[(ci, ci)] = b.project(&f);
            let mut j = i;
            while tree.segments[j].parent != 0 {
                f = data.segment_transform[j].force_to_parent(&f);
                j = tree.segments[j].parent;
                let bj = &tree.segments[j];
                if bj.coordinate < nq {
                    let m = bj.project(&f);
                    data.mass_matrix[(ci, bj.coordinate)] = m;
                    data.mass_matrix[(bj.coordinate, ci)] = m;
                }
            }
        }
        if b.parent != 0 {
            let moved = data.articulated[i].to_parent(&data.segment_transform[i]);
            data.articulated[b.parent].add_assign(&moved);
        }
    }
    Ok(&data.mass_matrix)
}
