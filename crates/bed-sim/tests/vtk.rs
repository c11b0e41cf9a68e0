//! The ParaView files read back by an independent reader (vtkio), values exact.

use bed_sim::vtk::{VtkFormat, read_array, write_gas_vti, write_particles_vtp, write_pvd};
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
fn ascii_files_read_back_exactly() {
    read_back(VtkFormat::Ascii);
}

/// Writes particles and gas in `format`, reads them back with vtkio and with
/// [`read_array`], and checks every value to the bit. (vtkio's XML parser cannot read
/// raw appended data that happens to hold a `<` byte, so the binary files are checked
/// against the ASCII ones below, and were checked once with VTK itself: docs/bed-sim.md.)
fn read_back(format: VtkFormat) {
    let dir = std::env::temp_dir().join(format!("fluidbed-vtk-{format:?}-{}", std::process::id()));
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
    write_particles_vtp(&vtp, &p, &h0, format).unwrap();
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
    assert_eq!(read_array(&vtp, "velocity").unwrap(), get("velocity"));
    let text = String::from_utf8_lossy(&std::fs::read(&vtp).unwrap()).into_owned();
    assert_eq!(text.matches("format=\"ascii\"").count(), 8, "every array");

    let grid = Grid::planar(3, 4, 0.03, 0.08, 0.004).unwrap();
    let bc = Boundaries {
        inlets: vec![Inlet::new(0.0, 0.03, 0.5)],
        top: Top::Outlet { pressure: 0.0 },
    };
    let mut gas = GasSolver::try_new(grid, GasSettings::air(), bc).unwrap();
    let eps: Vec<f64> = (0..grid.cells()).map(|c| 0.5 + 0.04 * c as f64).collect();
    gas.step(1e-4, &eps, &Exchange::none(grid.cells())).unwrap();
    let vti = dir.join("g.vti");
    write_gas_vti(&vti, &gas, format).unwrap();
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
    assert_eq!(read_array(&vti, "p").unwrap(), gas.pressure());

    let pvd = dir.join("series.pvd");
    write_pvd(&pvd, &[(0.0, "p.vtp".into()), (0.05, "p.vtp".into())]).unwrap();
    let text = std::fs::read_to_string(&pvd).unwrap();
    assert_eq!(text.matches("<DataSet timestep=").count(), 2);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn binary_files_hold_the_ascii_files_values_to_the_bit() {
    let dir = std::env::temp_dir().join(format!("fluidbed-vtk-binary-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut p = Particles::default();
    for i in 0..300 {
        let x = [
            0.002 + 1e-4 * i as f64,
            0.003 + 0.01 * (i % 7) as f64,
            0.002,
        ];
        let k = p.push(x, 0.002, 2700.0).unwrap();
        // Values whose bytes include every byte value, '<' and '&' among them.
        p.vel[k] = [
            f64::from_bits(0x3c26_3e22_0000_0000 + i as u64),
            -1.0 / 3.0,
            1e-300,
        ];
        p.omega[k] = [0.0, f64::MIN_POSITIVE, 7.0 + i as f64];
    }
    let h0: Vec<f64> = (0..300).map(|i| 0.001 * i as f64).collect();
    let (bin, txt) = (dir.join("b.vtp"), dir.join("a.vtp"));
    write_particles_vtp(&bin, &p, &h0, VtkFormat::Binary).unwrap();
    write_particles_vtp(&txt, &p, &h0, VtkFormat::Ascii).unwrap();
    for name in [
        "velocity",
        "angular_velocity",
        "radius",
        "id",
        "initial_height",
        "Points",
    ] {
        let b = read_array(&bin, name).unwrap();
        assert_eq!(b, read_array(&txt, name).unwrap(), "{name}");
        assert_eq!(b.len() % 300, 0, "{name}");
    }
    assert_eq!(
        read_array(&bin, "velocity").unwrap(),
        p.vel.iter().flatten().copied().collect::<Vec<_>>()
    );
    let (nb, na) = (file_len(&bin), file_len(&txt));
    assert!(nb < na, "binary {nb} B, ascii {na} B");
    // A cut file is refused, not misread.
    let bytes = std::fs::read(&bin).unwrap();
    let cut = dir.join("cut.vtp");
    std::fs::write(&cut, &bytes[..bytes.len() - 400]).unwrap();
    let e = read_array(&cut, "offsets").map(|v| v.len());
    assert!(e.is_err(), "{e:?}");
    std::fs::remove_dir_all(&dir).ok();
}

fn file_len(p: &std::path::Path) -> u64 {
    std::fs::metadata(p).unwrap().len()
}
