//! `fluidbed defluidize`: one run stepping the superficial velocity down from fluidized
//! to packed (the seed's §3.2), then the defluidization curve, its plot and u_mf.

use super::run::{SceneArgs, load_scene_file};
use super::{CliError, plot};
use bed_sim::defluidization::{self, Plan, PlanFile, StepStats};
use bed_sim::umf::{BranchForm, PackedBedProps, UmfFit, fit_umf, umf_balance};
use bed_sim::{DragModel, Scene, prepared_bed, run_scene};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The seed's u_mf (Table 4, m/s) per drag model.
const SEED_UMF: [(&str, f64); 3] = [("gidaspow", 1.7), ("di-felice", 1.8), ("ehkl", 1.9)];

#[derive(Debug, clap::Args)]
pub struct DefluidizeArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Drag model, overriding the scene's [coupling.drag] model.
    #[arg(long)]
    drag: Option<String>,
    /// Superficial velocity of the first step (m/s), fluidized; the seed's 3.2 is its
    /// 48 m/s jet through the 10 mm orifice of the 0.15 m bed.
    #[arg(long, default_value_t = 3.2)]
    from: f64,
    /// Superficial velocity of the last step (m/s).
    #[arg(long, default_value_t = 0.2)]
    to: f64,
    /// Velocity steps, --from and --to included, equally spaced.
    #[arg(long, default_value_t = 20)]
    steps: usize,
    /// Bed time of each step (s).
    #[arg(long, default_value_t = 10.0)]
    hold: f64,
    /// Bed time at the start of each step left out of its statistics (s).
    #[arg(long, default_value_t = 2.0)]
    settle: f64,
    /// Output folder: the run's files (resumable with `fluidbed run --resume DIR`),
    /// defluidize.json (the plan), defluidization.csv and defluidization.png.
    #[arg(long)]
    out: PathBuf,
    /// No progress output.
    #[arg(long, short)]
    quiet: bool,
}

pub fn defluidize(a: DefluidizeArgs) -> Result<(), CliError> {
    let plan = Plan {
        from: a.from,
        to: a.to,
        steps: a.steps,
        hold: a.hold,
        settle: a.settle,
    };
    let bad = |e: bed_sim::SceneError| {
        let text = e.to_string();
        match ["--from", "--to", "--steps", "--hold", "--settle"]
            .into_iter()
            .find(|o| text.starts_with(o))
        {
            Some(option) => CliError::BadOption {
                option,
                message: text,
            },
            None => CliError::Scene {
                path: "the defluidization scene".into(),
                message: text,
            },
        }
    };
    plan.validate().map_err(bad)?;
    let mut base = a.scene.load(None)?;
    if let Some(d) = &a.drag {
        let o = bed_sim::Overrides {
            drag: Some(d.clone()),
            ..Default::default()
        };
        base = base.with_overrides(&o).map_err(bad)?;
    }
    let scene = plan.scene(&base).map_err(bad)?;
    let (par, pool) = a.scene.par()?;
    a.scene.check_cost(&scene, false, a.quiet)?;
    bed_sim::layout::prepare_out_dir(&a.out, a.scene.force).map_err(CliError::Sim)?;
    pool.install(|| {
        let (bed, _) = prepared_bed(&scene, &a.scene.beds, par).map_err(CliError::Sim)?;
        let m = bed_sim::bed::measure(&bed.particles, scene.bed.width, scene.bed.thickness)
            .map_err(CliError::Sim)?;
        let weight = scene.weight_per_area(bed.particles.mass.iter().sum());
        let file = PlanFile {
            plan,
            porosity: m.porosity_bulk,
            bed_weight_pa: weight,
        };
        defluidization::write_plan(&a.out, &file).map_err(CliError::Sim)?;
        let mut next = 0;
        run_scene(&scene, bed, Some(&a.out), par, |d, _| {
            let starts =
                next < plan.steps && d.t >= next as f64 * plan.hold - 0.5 * scene.time.fluid_dt;
            if !a.quiet && starts {
                eprintln!(
                    "step {} of {}: U = {:.4} m/s from t = {} s",
                    next + 1,
                    plan.steps,
                    plan.velocity(next),
                    next as f64 * plan.hold
                );
                next += 1;
            }
        })
        .map_err(CliError::Sim)?;
        analyse(&a.out, &file)
    })
}

/// The defluidization curve of the finished run in `dir` (plan `file`): writes
/// defluidization.csv and .png, prints u_mf with the seed's and the drag laws' as JSON.
pub fn analyse(dir: &Path, file: &PlanFile) -> Result<(), CliError> {
    let (scene, _) = load_scene_file(Some(&dir.join(bed_sim::layout::SCENE)))?;
    let curve = defluidization::step_stats(dir, &file.plan).map_err(CliError::Sim)?;
    defluidization::write_curve(dir, &curve).map_err(CliError::Sim)?;
    let u: Vec<f64> = curve.iter().map(|s| s.u_superficial).collect();
    let dp: Vec<f64> = curve.iter().map(|s| s.dp_mean).collect();
    let fit = fit_umf(&u, &dp, BranchForm::Ergun);
    let lines = fit_umf(&u, &dp, BranchForm::Line);
    let png = dir.join(defluidization::CURVE_PNG);
    draw(&png, &curve, fit.as_ref().ok(), file.bed_weight_pa)?;
    let field = match &fit {
        Ok(f) => umf_field(dir, &file.plan, f.u_mf, &scene)?,
        Err(_) => None,
    };
    let bed = file.porosity.map(|eps_g| PackedBedProps {
        eps_g,
        d_p: scene.sauter_diameter(),
        rho_p: scene.mean_density(),
        rho_g: scene.gas_density(),
        mu_g: scene.gas.viscosity,
        g: -scene.gravity[1],
    });
    let law = |m: DragModel| bed.and_then(|b| umf_balance(m, &b).ok());
    let seed: serde_json::Map<String, serde_json::Value> = SEED_UMF
        .iter()
        .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
        .collect();
    println!(
        "{}",
        serde_json::json!({
            "defluidization": dir.join(defluidization::CURVE_CSV).display().to_string(),
            "plot": png.display().to_string(),
            "steps": curve.len(),
            "drag": scene.coupling.drag.to_string(),
            "u_mf_m_s": fit.as_ref().ok().map(|f| f.u_mf),
            "u_mf_std_m_s": fit.as_ref().ok().map(|f| f.u_mf_std),
            "u_mf_packed_points": fit.as_ref().ok().map(|f| f.packed_points),
            "u_mf_break_p": fit.as_ref().ok().map(|f| f.break_p),
            "u_mf_note": fit.as_ref().err().map(ToString::to_string),
            "u_mf_two_lines_m_s": lines.as_ref().ok().map(|f| f.u_mf),
            "u_mf_two_lines_std_m_s": lines.as_ref().ok().map(|f| f.u_mf_std),
            "u_mf_two_lines_note": lines.as_ref().err().map(ToString::to_string),
            "porosity_at_u_mf_png": field.as_ref().map(|f| f.png.display().to_string()),
            "porosity_at_u_mf_step_m_s": field.as_ref().map(|f| f.u_step),
            "porosity_at_u_mf_snapshots": field.as_ref().map(|f| f.snapshots),
            "u_mf_seed_table_4_m_s": seed,
            "u_mf_ergun_m_s": law(DragModel::Ergun),
            "u_mf_wen_yu_m_s": law(DragModel::WenYu),
            "porosity": file.porosity,
            "bed_weight_pa": file.bed_weight_pa,
        })
    );
    Ok(())
}

/// The porosity field at u_mf drawn by [`umf_field`].
struct UmfField {
    /// The picture.
    png: std::path::PathBuf,
    /// The superficial velocity of the step it averages (m/s).
    u_step: f64,
    /// Gas snapshots averaged.
    snapshots: usize,
}

/// The seed's Fig. 6: the porosity field (with the gas velocity) averaged over the gas
/// snapshots of the step nearest `u_mf`, after its settling time, as
/// [`defluidization::UMF_FIELD_PNG`]; `None` when the run wrote no gas snapshots then.
fn umf_field(
    dir: &Path,
    plan: &defluidization::Plan,
    u_mf: f64,
    scene: &Scene,
) -> Result<Option<UmfField>, CliError> {
    let k = defluidization::nearest_step(plan, u_mf);
    let snaps = defluidization::step_gas_snapshots(dir, plan, k).map_err(CliError::Sim)?;
    let Some(((t_first, _), (t_last, _))) = snaps.first().zip(snaps.last()) else {
        return Ok(None);
    };
    let (mut eps, mut u) = (Vec::new(), Vec::new());
    for (_, vti) in &snaps {
        let (e, v) = super::report::read_gas_fields(vti, scene)?;
        if eps.is_empty() {
            (eps, u) = (vec![0.0; e.len()], vec![0.0; v.len()]);
        }
        eps.iter_mut().zip(&e).for_each(|(s, x)| *s += x);
        u.iter_mut().zip(&v).for_each(|(s, x)| *s += x);
    }
    let n = snaps.len() as f64;
    eps.iter_mut().for_each(|s| *s /= n);
    u.iter_mut().for_each(|s| *s /= n);
    let u_step = plan.velocity(k);
    let png = dir.join(defluidization::UMF_FIELD_PNG);
    let when = format!("U {u_step:.2} m/s, mean t {t_first:.1}-{t_last:.1} s");
    super::report::gas_fields_picture(&png, &eps, &u, &when, scene)?;
    Ok(Some(UmfField {
        png,
        u_step,
        snapshots: snaps.len(),
    }))
}

/// The seed's Fig. 5: mean Δp against superficial velocity, with each step's standard
/// deviation, the bed weight per area, and the fitted packed branch (Ergun's form) and
/// plateau meeting at u_mf.
fn draw(
    path: &Path,
    curve: &[StepStats],
    fit: Option<&UmfFit>,
    weight: f64,
) -> Result<(), CliError> {
    let err = |e: &dyn std::fmt::Display| plot::err(path, e);
    plot::font();
    let kpa = |x: f64| x / 1000.0;
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (_, x1) = plot::bounds(curve.iter().map(|s| s.u_superficial));
    let (_, y1) = plot::bounds(
        curve
            .iter()
            .map(|s| kpa(s.dp_mean + s.dp_std))
            .chain([kpa(weight)]),
    );
    let mut chart = ChartBuilder::on(&root)
        .caption("Defluidization curve", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..x1, 0.0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("superficial gas velocity U (m/s)")
        .y_desc("mean dp (kPa)")
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(&e))?;
    let pts: Vec<(f64, f64)> = curve
        .iter()
        .map(|s| (s.u_superficial, kpa(s.dp_mean)))
        .collect();
    chart
        .draw_series(LineSeries::new(pts.iter().copied(), &BLUE))
        .map_err(|e| err(&e))?
        .label("mean dp per step (bars: std)")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLUE));
    chart
        .draw_series(pts.iter().map(|&p| Circle::new(p, 4, BLUE.filled())))
        .map_err(|e| err(&e))?;
    chart
        .draw_series(curve.iter().map(|s| {
            let (u, m, d) = (s.u_superficial, kpa(s.dp_mean), kpa(s.dp_std));
            PathElement::new([(u, m - d), (u, m + d)], BLUE)
        }))
        .map_err(|e| err(&e))?;
    let green = RGBColor(0, 140, 60);
    chart
        .draw_series(DashedLineSeries::new(
            [(0.0, kpa(weight)), (x1, kpa(weight))],
            8,
            6,
            green.stroke_width(2),
        ))
        .map_err(|e| err(&e))?
        .label(format!("bed weight / area {:.3}", kpa(weight)))
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], green.stroke_width(2)));
    if let Some(f) = fit {
        for (branch, a, b) in [(f.packed, 0.0, f.u_mf), (f.fluidized, f.u_mf, x1)] {
            let along = (0..=40).map(|i| {
                let u = a + (b - a) * f64::from(i) / 40.0;
                (u, kpa(branch.at(u)))
            });
            chart
                .draw_series(LineSeries::new(along, RED.mix(0.7).stroke_width(2)))
                .map_err(|e| err(&e))?;
        }
        chart
            .draw_series(DashedLineSeries::new(
                [(f.u_mf, 0.0), (f.u_mf, y1)],
                5,
                5,
                RED.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(format!("u_mf = {:.3} ± {:.3} m/s", f.u_mf, f.u_mf_std))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], RED.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}
