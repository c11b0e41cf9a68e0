//! The ParaView files read back by an independent reader (vtkio), values exact.

use bed_sim::vtk::{write_gas_vti, write_particles_vtp, write_pvd};
use dem_contact::Particles;
use fv_gas::{Boundaries, Exchange, GasSettings, GasSolver, Grid, Inlet, Top};
use vtkio::model::{Attribute, DataSet, IOBuffer, Piece};

fn f64s(a: &Attribute) -> (String, Vec<f64>) {
    let Attribute::DataArray(d) = a else {
        panic!("a data array")
    };
    let v = match &d.data {
        IOBuffer::F64(v) => v.clone(),
        other => panic!("{}: not Float64: {other:?}", d.name),
    };
    (d.name.clone(), v)
}

#[test]
fn particles_and_gas_read_back_exactly() {
    let dir = std::env::temp_dir().join(format!("fluidbed-vtk-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut p = Particles::default();
    for i in 0..5 {
        let k = p
            .push([0.01 + 0.004 * i as f64, 0.02, 0.002], 0.002, 2700.0)
            .unwrap();
        p.vel[k] = [0.1 * i as f64, -1.0 / 3.0, 0.0];
        p.omega[k] = [0.0, 0.0, 7.0 + i as f64];
    }
    let h0: Vec<f64> = (0..5).map(|i| 0.001 * i as f64).collect();
    let vtp = dir.join("p.vtp");
    write_particles_vtp(&vtp, &p, &h0).unwrap();
    let DataSet::PolyData { pieces, .. } = vtkio::Vtk::import(&vtp).unwrap().data else {
        panic!("PolyData")
    };
    let Piece::Inline(piece) = &pieces[0] else {
        panic!("inline")
    };
    assert_eq!(piece.num_points(), 5);
    let pts = piece.points.clone().into_vec::<f64>().unwrap();
    assert_eq!(pts, p.pos.iter().flatten().copied().collect::<Vec<_>>());
    let arrays: Vec<_> = piece.data.point.iter().map(f64s).collect();
    let get = |n: &str| arrays.iter().find(|a| a.0 == n).unwrap().1.clone();
    assert_eq!(
        get("velocity"),
        p.vel.iter().flatten().copied().collect::<Vec<_>>()
    );
    assert_eq!(
        get("angular_velocity"),
        p.omega.iter().flatten().copied().collect::<Vec<_>>()
    );
    assert_eq!(get("radius"), p.radius);
    assert_eq!(get("id"), vec![0.0, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!(get("initial_height"), h0);

    let grid = Grid::planar(3, 4, 0.03, 0.08, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.0, 0.03, 0.5)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
    let eps: Vec<f64> = (0..grid.cells()).map(|c| 0.5 + 0.04 * c as f64).collect();
    gas.step(1e-4, &eps, &Exchange::none(grid.cells())).unwrap();
    let vti = dir.join("g.vti");
    write_gas_vti(&vti, &gas).unwrap();
    let DataSet::ImageData {
        extent,
        spacing,
        pieces,
        ..
    } = vtkio::Vtk::import(&vti).unwrap().data
    else {
        panic!("ImageData")
    };
    assert_eq!(format!("{extent:?}"), "Ranges([0..=3, 0..=4, 0..=1])");
    assert_eq!(spacing, [0.01f32, 0.02, 0.004]);
    let Piece::Inline(piece) = &pieces[0] else {
        panic!("inline")
    };
    let arrays: Vec<_> = piece.data.cell.iter().map(f64s).collect();
    let get = |n: &str| arrays.iter().find(|a| a.0 == n).unwrap().1.clone();
    assert_eq!(get("eps_g"), eps);
    assert_eq!(get("p"), gas.pressure());
    let u: Vec<f64> = (0..grid.cells())
        .flat_map(|c| gas.cell_velocity(c))
        .collect();
    assert_eq!(get("u_g"), u);

    let pvd = dir.join("series.pvd");
    write_pvd(&pvd, &[(0.0, "p.vtp".into()), (0.05, "p.vtp".into())]).unwrap();
    let text = std::fs::read_to_string(&pvd).unwrap();
    assert_eq!(text.matches("<DataSet timestep=").count(), 2);
    std::fs::remove_dir_all(&dir).ok();
}
