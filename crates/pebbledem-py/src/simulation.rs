//! The `Simulation` class: the core's simulation, its set-up, stepping and
//! read-back, with arrays and errors converted at the seam.

use numpy::{IntoPyArray, PyArray1, PyArray2};
use pebbledem_core as core;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{ids_u8, indices_usize, material, pairs_i64, props, props_dict, vec1, vec2};
use crate::errors::{input, to_py};
use crate::{arr1, arr2};

/// A bonded-particle simulation. See `pebbledem.Simulation` for the
/// documented Python API built on top of this class.
#[pyclass(module = "pebbledem._core")]
pub(crate) struct Simulation {
    inner: core::Simulation,
}

fn material_table(materials: &Bound<'_, PyList>) -> PyResult<core::MaterialTable> {
    let mut mats = Vec::new();
    for (k, m) in materials.iter().enumerate() {
        let d = m.cast::<PyDict>().map_err(|_| input(format!("`materials[{k}]` must be a dict")))?;
        mats.push(material(d, &format!("materials[{k}]"))?);
    }
    core::MaterialTable::new(mats).map_err(to_py)
}

#[pymethods]
impl Simulation {
    /// Every keyword left out (or None) takes the core's default
    /// (`core::schema`, exported as `PARAM_SCHEMA`); `dt=None` picks the step
    /// automatically, `sleep_speed=None` leaves sleeping off.
    #[new]
    #[pyo3(signature = (positions, radii, material_ids, materials, *, thickness=None, local_damping=None,
                        gravity=None, safety=None, dt=None, threads=None, density_scale=None, skin_factor=None,
                        critical_step=None, sleep_speed=None, sleep_time=None))]
    #[allow(clippy::too_many_arguments)] // a Python keyword signature, one argument per parameter
    fn new(
        positions: &Bound<'_, PyAny>,
        radii: &Bound<'_, PyAny>,
        material_ids: &Bound<'_, PyAny>,
        materials: &Bound<'_, PyList>,
        thickness: Option<f64>,
        local_damping: Option<f64>,
        gravity: Option<(f64, f64)>,
        safety: Option<f64>,
        dt: Option<f64>,
        threads: Option<usize>,
        density_scale: Option<f64>,
        skin_factor: Option<f64>,
        critical_step: Option<&str>,
        sleep_speed: Option<f64>,
        sleep_time: Option<f64>,
    ) -> PyResult<Self> {
        let pos = vec2(positions, "positions")?;
        let rad = vec1(radii, "radii")?;
        let mat = ids_u8(material_ids, "material_ids")?;
        let table = material_table(materials)?;
        let d = core::Params::default();
        let params = core::Params {
            thickness: thickness.unwrap_or(d.thickness),
            local_damping: local_damping.unwrap_or(d.local_damping),
            gravity: gravity.map_or(d.gravity, |g| [g.0, g.1]),
            safety: safety.unwrap_or(d.safety),
            dt,
            skin_factor: skin_factor.unwrap_or(d.skin_factor),
            threads: threads.unwrap_or(d.threads),
            density_scale: density_scale.unwrap_or(d.density_scale),
            system_step: match critical_step {
                None => d.system_step,
                Some(w) if core::schema::CRITICAL_STEPS.contains(&w) => w == "system",
                Some(w) => {
                    return Err(to_py(core::Error::input("critical_step", w, core::schema::CRITICAL_STEP.allowed())))
                }
            },
            sleep: sleep_speed
                .map(|speed| core::Sleep { speed, time: sleep_time.unwrap_or(core::schema::SLEEP_TIME.float()) }),
        };
        let inner = core::Simulation::new(pos, rad, mat, table, params).map_err(to_py)?;
        Ok(Simulation { inner })
    }

    /// Sets the contact parameters between materials `a` and `b` (a dict with
    /// the keys of a material minus `name` and `density`).
    fn set_pair(&mut self, a: usize, b: usize, params: &Bound<'_, PyDict>) -> PyResult<()> {
        let p = props(params, &format!("pair({a},{b})"))?;
        let mut table = self.inner.materials().clone();
        table.set_pair(a, b, p).map_err(to_py)?;
        self.inner.set_materials(table).map_err(to_py)
    }

    /// Parameters of contacts between materials `a` and `b`, as a dict.
    fn pair_params<'py>(&self, py: Python<'py>, a: u8, b: u8) -> PyResult<Bound<'py, PyDict>> {
        let n = self.inner.materials().len();
        if a as usize >= n || b as usize >= n {
            return Err(input(format!("material ids ({a}, {b}) must be < {n}")));
        }
        props_dict(py, self.inner.materials().pair(a, b))
    }

    #[pyo3(signature = (a, b, velocity=(0.0, 0.0), friction=0.0))]
    fn add_wall(&mut self, a: (f64, f64), b: (f64, f64), velocity: (f64, f64), friction: f64) -> PyResult<usize> {
        self.inner.add_wall([a.0, a.1], [b.0, b.1], [velocity.0, velocity.1], friction).map_err(to_py)
    }

    /// Adds a translation-only rigid body with polygon faces (vertices (K, 2),
    /// m, counter-clockwise); `dynamic` False makes it kinematic (velocity held).
    #[pyo3(signature = (vertices, mass, velocity=(0.0, 0.0), friction=0.0, dynamic=true))]
    fn add_body(
        &mut self,
        vertices: &Bound<'_, PyAny>,
        mass: f64,
        velocity: (f64, f64),
        friction: f64,
        dynamic: bool,
    ) -> PyResult<usize> {
        let v = vec2(vertices, "vertices")?;
        let motion = if dynamic { core::BodyMotion::Dynamic } else { core::BodyMotion::Kinematic };
        self.inner.add_body(&v, mass, [velocity.0, velocity.1], friction, motion).map_err(to_py)
    }

    /// One rigid body made of several closed polygons (a bit's cutters).
    fn add_body_parts(
        &mut self,
        parts: Vec<Bound<'_, PyAny>>,
        mass: f64,
        velocity: (f64, f64),
        friction: f64,
        dynamic: bool,
    ) -> PyResult<usize> {
        let vs = parts.iter().map(|p| vec2(p, "vertices")).collect::<PyResult<Vec<_>>>()?;
        let refs: Vec<&[[f64; 2]]> = vs.iter().map(|v| v.as_slice()).collect();
        let motion = if dynamic { core::BodyMotion::Dynamic } else { core::BodyMotion::Kinematic };
        self.inner.add_body_parts(&refs, mass, [velocity.0, velocity.1], friction, motion).map_err(to_py)
    }

    /// Weight on bit (N, downwards) and composite impact (q_h, q_v, freq Hz) of body `b`.
    #[pyo3(signature = (body, *, f_wob, q_h, q_v, freq))]
    fn set_body_impact(&mut self, body: usize, f_wob: f64, q_h: f64, q_v: f64, freq: f64) -> PyResult<()> {
        self.inner.set_body_impact(body, core::drive::Impact { q_h, q_v, freq, f_wob }).map_err(to_py)
    }

    /// Horizontal drive chain of body `b` (SI); it pulls the body's own mass.
    #[pyo3(signature = (body, *, v_t, k_hp, c_hp, m_eq, k_hb, c_hb))]
    #[allow(clippy::too_many_arguments)] // a Python keyword signature, one argument per parameter
    fn set_body_drive(
        &mut self,
        body: usize,
        v_t: f64,
        k_hp: f64,
        c_hp: f64,
        m_eq: f64,
        k_hb: f64,
        c_hb: f64,
    ) -> PyResult<()> {
        let p = core::drive::DriveParams { v_t, k_hp, c_hp, m_eq, k_hb, c_hb };
        self.inner.set_body_drive(body, p).map_err(to_py)
    }

    /// Axial drill-string stage of body `b` (SI, downward positive): the
    /// hook's feed rate or hookload, the string's spring and damper, the
    /// axial mass, the bit stage's spring and damper.
    #[pyo3(signature = (body, *, feed_rate, hook_force, k_axial, c_axial, m_axial, k_bit_axial, c_bit_axial))]
    #[allow(clippy::too_many_arguments)] // a Python keyword signature, one argument per parameter
    fn set_body_axial(
        &mut self,
        body: usize,
        feed_rate: f64,
        hook_force: f64,
        k_axial: f64,
        c_axial: f64,
        m_axial: f64,
        k_bit_axial: f64,
        c_bit_axial: f64,
    ) -> PyResult<()> {
        let p = core::drive::AxialParams { feed_rate, hook_force, k_axial, c_axial, m_axial, k_bit_axial, c_bit_axial };
        self.inner.set_body_axial(body, p).map_err(to_py)
    }

    /// Stribeck friction on the faces of body `b`.
    #[pyo3(signature = (body, *, mu_s, mu_d, v_r))]
    fn set_body_stribeck(&mut self, body: usize, mu_s: f64, mu_d: f64, v_r: f64) -> PyResult<()> {
        self.inner.set_body_stribeck(body, core::Stribeck { mu_s, mu_d, v_r }).map_err(to_py)
    }

    /// Vertical inertia of body `b` (kg); default its mass.
    fn set_body_vertical_mass(&mut self, body: usize, mass: f64) -> PyResult<()> {
        self.inner.set_body_vertical_mass(body, mass).map_err(to_py)
    }

    /// Normal dashpot ratio β_n of body `b`'s contacts, in [0, 1].
    fn set_body_contact_damping(&mut self, body: usize, damp_n: f64) -> PyResult<()> {
        self.inner.set_body_contact_damping(body, damp_n).map_err(to_py)
    }

    fn set_body_velocity(&mut self, body: usize, velocity: (f64, f64)) -> PyResult<()> {
        self.inner.set_body_velocity(body, [velocity.0, velocity.1]).map_err(to_py)
    }

    /// State of body `b`: dict with velocity, displacement, contact_force
    /// (force of the rock on the body), mass, work_on_rock (J, integrated
    /// every step), with a drive chain x_p, x_m, v_m, x_c, v_c, thrust, and
    /// with an axial stage (downward positive) hook, axial_mass_disp,
    /// axial_mass_vel, wob (the bit stage's force on the body) (SI).
    fn body_state<'py>(&self, py: Python<'py>, body: usize) -> PyResult<Bound<'py, PyDict>> {
        let b = self.inner.bodies().get(body).ok_or_else(|| input(format!("`body` = {body}: no such body")))?;
        let d = PyDict::new(py);
        d.set_item("velocity", (b.vel[0], b.vel[1]))?;
        d.set_item("displacement", (b.disp[0], b.disp[1]))?;
        d.set_item("contact_force", (b.contact_force[0], b.contact_force[1]))?;
        d.set_item("mass", b.mass)?;
        d.set_item("vertical_mass", b.mass_v)?;
        d.set_item("work_on_rock", b.work)?;
        // The rock's force on each part (its contacts are held on the part's first wall).
        let walls = self.inner.walls();
        let mut at = 0;
        let mut parts = Vec::with_capacity(b.parts.len());
        for &n in &b.parts {
            let f = walls[b.walls[at]].force;
            parts.push((f[0], f[1]));
            at += n;
        }
        d.set_item("part_forces", parts)?;
        if let Some(dr) = &b.drive {
            d.set_item("x_p", dr.x_p())?;
            d.set_item("x_m", dr.x_m())?;
            d.set_item("v_m", dr.v_m())?;
            d.set_item("x_c", dr.x_c())?;
            d.set_item("v_c", dr.v_c())?;
            d.set_item("thrust", dr.thrust())?;
        }
        if let Some(a) = &b.axial {
            d.set_item("hook", a.chain.x_p())?;
            d.set_item("axial_mass_disp", a.chain.x_m())?;
            d.set_item("axial_mass_vel", a.chain.v_m())?;
            d.set_item("wob", a.wob())?;
        }
        Ok(d)
    }

    /// The full state as bytes (a checkpoint; see `pebbledem.checkpoint`).
    fn to_state_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        pyo3::types::PyBytes::new(py, &self.inner.to_state_bytes())
    }

    /// Rebuilds a simulation from `to_state_bytes`; it continues bit-identically.
    #[staticmethod]
    fn from_state_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(Simulation { inner: core::Simulation::from_state_bytes(data).map_err(to_py)? })
    }

    fn clear_walls(&mut self) {
        self.inner.clear_walls();
    }

    fn set_wall_velocity(&mut self, wall: usize, velocity: (f64, f64)) -> PyResult<()> {
        self.inner.set_wall_velocity(wall, [velocity.0, velocity.1]).map_err(to_py)
    }

    /// Puts wall `wall` under a stress servo: every step its velocity is
    /// `v·dir`, `v = gain·e + I`, `I += rate·gain·e`, `e = F·dir − target`
    /// (F the disks' force on the wall, N; gain in m/s per N).
    #[pyo3(signature = (wall, *, direction, target, gain, rate))]
    fn set_wall_servo(
        &mut self,
        wall: usize,
        direction: (f64, f64),
        target: f64,
        gain: f64,
        rate: f64,
    ) -> PyResult<()> {
        self.inner.set_wall_servo(wall, [direction.0, direction.1], target, gain, rate).map_err(to_py)
    }

    /// Changes the target force (N) of wall `wall`'s servo.
    fn set_wall_servo_target(&mut self, wall: usize, target: f64) -> PyResult<()> {
        self.inner.set_wall_servo_target(wall, target).map_err(to_py)
    }

    /// Takes wall `wall` off its servo.
    fn clear_wall_servo(&mut self, wall: usize) {
        self.inner.clear_wall_servo(wall);
    }

    /// (mean force along the servo direction since the last call (N), steps
    /// averaged, integral term (m/s)); resets the mean.
    fn take_wall_servo_mean(&mut self, wall: usize) -> PyResult<(f64, u64, f64)> {
        self.inner.take_wall_servo_mean(wall).map_err(to_py)
    }

    /// Forces on the walls (W, 2), N.
    fn wall_forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let f: Vec<[f64; 2]> = self.inner.walls().iter().map(|w| w.force).collect();
        arr2(py, &f)
    }

    /// Wall end points (W, 4): ax, ay, bx, by (m).
    fn wall_segments<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let w = self.inner.walls();
        let flat: Vec<f64> = w.iter().flat_map(|w| [w.a[0], w.a[1], w.b[0], w.b[1]]).collect();
        numpy::ndarray::Array2::from_shape_vec((w.len(), 4), flat).expect("shape").into_pyarray(py)
    }

    fn set_fixed(&mut self, indices: &Bound<'_, PyAny>, fixed: bool) -> PyResult<()> {
        let idx = indices_usize(indices, "indices")?;
        self.inner.set_fixed_many(&idx, fixed).map_err(to_py)
    }

    /// Replaces the anchors: disk `indices[q]` held at `x0[q]` (m) by
    /// springs `k[q]` (N/m) and dashpots `c[q]` (N·s/m) along x and y
    /// (`pebbledem_core::Anchor`); empty arrays remove them.
    fn set_anchors(
        &mut self,
        indices: &Bound<'_, PyAny>,
        x0: &Bound<'_, PyAny>,
        k: &Bound<'_, PyAny>,
        c: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let idx = indices_usize(indices, "indices")?;
        let (x0, k, c) = (vec2(x0, "x0")?, vec2(k, "k")?, vec2(c, "c")?);
        for (name, len) in [("x0", x0.len()), ("k", k.len()), ("c", c.len())] {
            if len != idx.len() {
                return Err(to_py(pebbledem_core::Error::input(
                    name,
                    format!("{len} rows"),
                    format!("one row per index ({})", idx.len()),
                )));
            }
        }
        let mut anchors = Vec::with_capacity(idx.len());
        for (q, &p) in idx.iter().enumerate() {
            let p = u32::try_from(p)
                .map_err(|_| to_py(pebbledem_core::Error::input(format!("indices[{q}]"), p, "a particle index")))?;
            anchors.push(pebbledem_core::Anchor { p, x0: x0[q], k: k[q], c: c[q] });
        }
        self.inner.set_anchors(&anchors).map_err(to_py)
    }

    /// The anchors, sorted by disk: a dict of `indices` (A,), `x0`, `k`,
    /// `c` (A, 2) in m, N/m and N·s/m.
    fn anchors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = self.inner.anchors();
        let d = PyDict::new(py);
        d.set_item("indices", arr1(py, a.iter().map(|a| a.p as i64).collect()))?;
        d.set_item("x0", arr2(py, &a.iter().map(|a| a.x0).collect::<Vec<_>>()))?;
        d.set_item("k", arr2(py, &a.iter().map(|a| a.k).collect::<Vec<_>>()))?;
        d.set_item("c", arr2(py, &a.iter().map(|a| a.c).collect::<Vec<_>>()))?;
        Ok(d)
    }

    /// Sets the domain box (x_min, y_min, x_max, y_max) in m, or clears it
    /// with None: free disks found outside it at a neighbour rebuild are taken
    /// out of the run (fixed where they are, at rest, their contacts and bonds
    /// deleted).
    #[pyo3(signature = (domain=None))]
    fn set_domain(&mut self, domain: Option<(f64, f64, f64, f64)>) -> PyResult<()> {
        self.inner.set_domain(domain.map(|b| [b.0, b.1, b.2, b.3])).map_err(to_py)
    }

    /// One domain box per group of particles: `boxes` (x_min, y_min, x_max,
    /// y_max) in m, `starts` the first particle of each group (ascending from
    /// 0); a disk that leaves its own group's box is taken out of the run.
    fn set_domains(&mut self, boxes: Vec<(f64, f64, f64, f64)>, starts: Vec<usize>) -> PyResult<()> {
        let b: Vec<[f64; 4]> = boxes.iter().map(|b| [b.0, b.1, b.2, b.3]).collect();
        self.inner.set_domains(&b, &starts).map_err(to_py)
    }

    /// The domain boxes, each with the first particle of its group.
    fn domains(&self) -> Vec<((f64, f64, f64, f64), usize)> {
        self.inner.domains().into_iter().map(|(b, s)| ((b[0], b[1], b[2], b[3]), s)).collect()
    }

    /// Indices of the disks taken out for leaving the domain, in order.
    fn escaped<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        arr1(py, self.inner.escaped().iter().map(|&k| k as i64).collect())
    }

    fn set_velocities(&mut self, velocities: &Bound<'_, PyAny>, angular_velocities: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = vec2(velocities, "velocities")?;
        let w = vec1(angular_velocities, "angular_velocities")?;
        self.inner.set_velocities(&v, &w).map_err(to_py)
    }

    fn set_external_loads(&mut self, forces: &Bound<'_, PyAny>, moments: &Bound<'_, PyAny>) -> PyResult<()> {
        let f = vec2(forces, "forces")?;
        let m = vec1(moments, "moments")?;
        self.inner.set_external_loads(&f, &m).map_err(to_py)
    }

    fn set_positions(&mut self, positions: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = vec2(positions, "positions")?;
        self.inner.set_positions(&p).map_err(to_py)
    }

    fn set_radii(&mut self, radii: &Bound<'_, PyAny>) -> PyResult<()> {
        let r = vec1(radii, "radii")?;
        self.inner.set_radii(&r).map_err(to_py)
    }

    fn set_material_ids(&mut self, material_ids: &Bound<'_, PyAny>) -> PyResult<()> {
        let ids = ids_u8(material_ids, "material_ids")?;
        self.inner.set_material_ids(&ids).map_err(to_py)
    }

    fn set_local_damping(&mut self, alpha: f64) -> PyResult<()> {
        self.inner.set_local_damping(alpha).map_err(to_py)
    }

    /// Sleeping of quiet disks: on with a speed `speed` (m/s) and a time
    /// `time` (s) over which a force is judged, off with `speed=None`.
    #[pyo3(signature = (speed, time = None))]
    fn set_sleep(&mut self, speed: Option<f64>, time: Option<f64>) -> PyResult<()> {
        let sleep = match (speed, time) {
            (None, _) => None,
            (Some(speed), Some(time)) => Some(core::Sleep { speed, time }),
            (Some(_), None) => {
                return Err(to_py(core::Error::input("sleep.time", "missing", "a time in seconds (> 0) with a speed")))
            }
        };
        self.inner.set_sleep(sleep).map_err(to_py)
    }
    /// The sleeping thresholds `(speed, time)` (m/s, s), or None when off.
    #[getter]
    fn sleep(&self) -> Option<(f64, f64)> {
        self.inner.params().sleep.map(|s| (s.speed, s.time))
    }
    /// `(chunks, skipped)`: pair chunks of the steps so far (chunks × steps)
    /// and those sleeping skipped.
    fn pair_chunks(&self) -> (u64, u64) {
        self.inner.pair_chunks()
    }
    /// Free disks at rest (zero velocity and spin): the disks asleep.
    fn resting(&self) -> usize {
        self.inner.resting()
    }

    fn set_threads(&mut self, threads: usize) -> PyResult<()> {
        self.inner.set_threads(threads).map_err(to_py)
    }

    #[pyo3(signature = (dt=None))]
    fn set_dt(&mut self, dt: Option<f64>) -> PyResult<()> {
        self.inner.set_dt(dt).map_err(to_py)
    }

    fn set_bond_seed(&mut self, seed: u64) {
        self.inner.set_bond_seed(seed);
    }

    fn bond_seed(&self) -> u64 {
        self.inner.bond_seed()
    }

    fn install_bonds(&mut self, gap: f64) -> PyResult<usize> {
        self.inner.install_bonds(gap).map_err(to_py)
    }

    fn bond_pairs(&mut self, pairs: &Bound<'_, PyAny>) -> PyResult<usize> {
        let p = pairs_i64(pairs, "pairs")?;
        self.inner.bond_pairs(&p).map_err(to_py)
    }

    fn reset_contact_forces(&mut self) {
        self.inner.reset_contact_forces();
    }

    fn zero_velocities(&mut self) {
        self.inner.zero_velocities();
    }

    /// Steps `steps` times with the GIL released, in chunks of `chunk` steps;
    /// between chunks it checks for Ctrl-C (raising KeyboardInterrupt with the
    /// state consistent at a chunk boundary) and calls `callback(done)`.
    #[pyo3(signature = (steps, chunk=None, callback=None))]
    fn run(
        &mut self,
        py: Python<'_>,
        steps: u64,
        chunk: Option<u64>,
        callback: Option<Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let chunk = chunk.unwrap_or_else(|| (2_000_000 / self.inner.len() as u64).clamp(1, 100_000));
        if chunk == 0 {
            return Err(input("`chunk` = 0: must be >= 1"));
        }
        let mut done = 0;
        while done < steps {
            let k = chunk.min(steps - done);
            let inner = &mut self.inner;
            py.detach(move || inner.run(k)).map_err(to_py)?;
            done += k;
            py.check_signals()?;
            if let Some(cb) = &callback {
                cb.call1((done,))?;
            }
        }
        Ok(())
    }

    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arr2(py, self.inner.positions())
    }
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arr2(py, self.inner.velocities())
    }
    fn rotations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.rotations().to_vec())
    }
    fn angular_velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.angular_velocities().to_vec())
    }
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arr2(py, self.inner.forces())
    }
    fn moments<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.moments().to_vec())
    }
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.radii().to_vec())
    }
    fn masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.masses().to_vec())
    }
    fn material_ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        arr1(py, self.inner.material_ids().iter().map(|&m| m as i64).collect())
    }
    fn fixed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        arr1(py, self.inner.fixed().to_vec())
    }
    fn coordination<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        arr1(py, self.inner.coordination().iter().map(|&c| c as i64).collect())
    }

    /// Pairs carrying force now (linear part active or bond intact):
    /// dict of arrays i, j, normal_force (N, compression +, linear part),
    /// force_x, force_y (total force on j, N), gap (m), bonded (bool).
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.inner.contact_table();
        let d = PyDict::new(py);
        d.set_item("i", arr1(py, t.i.iter().map(|&k| k as i64).collect()))?;
        d.set_item("j", arr1(py, t.j.iter().map(|&k| k as i64).collect()))?;
        d.set_item("normal_force", arr1(py, t.normal_force))?;
        d.set_item("force_x", arr1(py, t.force_x))?;
        d.set_item("force_y", arr1(py, t.force_y))?;
        d.set_item("gap", arr1(py, t.gap))?;
        d.set_item("bonded", arr1(py, t.bonded))?;
        Ok(d)
    }

    /// The critical step of the whole linearised assembly by Lanczos
    /// iterations (no safety factor): dict omega_max (rad/s), damping_max
    /// (1/s, the dashpots' top rate), bound_dt (s, the step limit with the
    /// residual and the dashpots), critical_dt (s,
    /// 2/omega_max), per_disk_dt (s, the per-disk estimate), iterations,
    /// residual (1/s²), links.
    #[pyo3(signature = (iterations=80))]
    fn system_critical_dt<'py>(&self, py: Python<'py>, iterations: usize) -> PyResult<Bound<'py, PyDict>> {
        let r = self.inner.system_critical_dt(iterations).map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("omega_max", r.omega_max)?;
        d.set_item("critical_dt", r.critical_dt)?;
        d.set_item("damping_max", r.damping_max)?;
        d.set_item("bound_dt", r.bound().unwrap_or(r.per_disk_dt))?;
        d.set_item("per_disk_dt", r.per_disk_dt)?;
        d.set_item("iterations", r.iterations)?;
        d.set_item("residual", r.residual)?;
        d.set_item("links", r.links)?;
        Ok(d)
    }

    /// Bonds, intact and broken: dict of arrays i, j, state (1 intact,
    /// 2 broken), normal_force (N, tension +), shear_force (N), moment (N·m).
    fn bonds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.inner.bond_table();
        let d = PyDict::new(py);
        d.set_item("i", arr1(py, t.i.iter().map(|&k| k as i64).collect()))?;
        d.set_item("j", arr1(py, t.j.iter().map(|&k| k as i64).collect()))?;
        d.set_item("state", arr1(py, t.state.iter().map(|&k| k as i64).collect()))?;
        d.set_item("normal_force", arr1(py, t.normal_force))?;
        d.set_item("shear_force", arr1(py, t.shear_force))?;
        d.set_item("moment", arr1(py, t.moment))?;
        d.set_item("ten_factor", arr1(py, t.ten_factor))?;
        d.set_item("coh_factor", arr1(py, t.coh_factor))?;
        Ok(d)
    }

    /// The break log: dict of arrays step, time (s), x, y (m), mode
    /// (0 tension, 1 shear), i, j, mat_i, mat_j.
    fn breaks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = self.inner.breaks();
        let d = PyDict::new(py);
        d.set_item("step", arr1(py, b.iter().map(|e| e.step as i64).collect()))?;
        d.set_item("time", arr1(py, b.iter().map(|e| e.time).collect()))?;
        d.set_item("x", arr1(py, b.iter().map(|e| e.pos[0]).collect()))?;
        d.set_item("y", arr1(py, b.iter().map(|e| e.pos[1]).collect()))?;
        d.set_item("mode", arr1(py, b.iter().map(|e| core::measure::break_mode_code(e.mode) as i64).collect()))?;
        d.set_item("i", arr1(py, b.iter().map(|e| e.i as i64).collect()))?;
        d.set_item("j", arr1(py, b.iter().map(|e| e.j as i64).collect()))?;
        d.set_item("mat_i", arr1(py, b.iter().map(|e| e.mat_i as i64).collect()))?;
        d.set_item("mat_j", arr1(py, b.iter().map(|e| e.mat_j as i64).collect()))?;
        Ok(d)
    }

    fn average_stress(&self, area: f64) -> PyResult<(f64, f64, f64)> {
        let s = self.inner.average_stress(area).map_err(to_py)?;
        Ok((s[0], s[1], s[2]))
    }

    #[getter]
    fn particles(&self) -> usize {
        self.inner.len()
    }
    #[getter]
    fn step_count(&self) -> u64 {
        self.inner.step_count()
    }
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }
    #[getter]
    fn stable_dt(&self) -> f64 {
        self.inner.stable_dt()
    }
    /// Settles a set-up change now (the step chosen, a stale neighbour list
    /// rebuilt), so that `dt` is the step the next step takes.
    fn settle(&mut self) -> PyResult<()> {
        self.inner.settle().map_err(to_py)
    }
    /// Critical step from the whole assembly (True) or the per-disk bound.
    fn set_system_step(&mut self, on: bool) {
        self.inner.set_system_step(on)
    }
    #[getter]
    fn system_step(&self) -> bool {
        self.inner.params().system_step
    }
    #[getter]
    fn dt_changes(&self) -> u64 {
        self.inner.dt_changes()
    }
    #[getter]
    fn thickness(&self) -> f64 {
        self.inner.params().thickness
    }
    #[getter]
    fn density_scale(&self) -> f64 {
        self.inner.params().density_scale
    }
    #[getter]
    fn local_damping(&self) -> f64 {
        self.inner.params().local_damping
    }
    #[getter]
    fn threads(&self) -> usize {
        self.inner.params().threads
    }
    /// The build of the pair kernel the steps run: "avx2" or "scalar"
    /// (the same bits either way; default the fastest this CPU runs).
    #[getter]
    fn pair_kernel(&self) -> &'static str {
        self.inner.pair_kernel().name()
    }
    #[setter]
    fn set_pair_kernel(&mut self, name: &str) -> PyResult<()> {
        let k = core::PairKernel::from_name(name).map_err(to_py)?;
        self.inner.set_pair_kernel(k).map_err(to_py)
    }
    fn kinetic_energy(&self) -> f64 {
        self.inner.kinetic_energy()
    }
    /// Starts (or restarts) the energy budget from the state now.
    fn start_energy(&mut self) {
        self.inner.start_energy()
    }
    /// Stops the energy budget.
    fn stop_energy(&mut self) {
        self.inner.stop_energy()
    }
    /// The energy budget now (J) as a dict, None unless started: the
    /// ledger's terms, the stored energies, and the totals with the closure.
    fn energy<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(b) = self.inner.energy() else { return Ok(None) };
        let d = PyDict::new(py);
        for (k, v) in core::Ledger::KEYS.iter().zip(b.ledger.to_array()) {
            d.set_item(*k, v)?;
        }
        d.set_item("steps", b.ledger.steps)?;
        for (k, v) in [
            ("strain_contacts", b.strain_contacts),
            ("strain_bonds", b.strain_bonds),
            ("kinetic_translation", b.kinetic_translation),
            ("kinetic_rotation", b.kinetic_rotation),
            ("work_in", b.work_in()),
            ("dissipated", b.dissipated()),
            ("strain", b.strain()),
            ("kinetic", b.kinetic()),
            ("closure", b.closure()),
            ("closure_error", b.closure_error()),
        ] {
            d.set_item(k, v)?;
        }
        Ok(Some(d))
    }
    fn state_checksum(&self) -> u64 {
        self.inner.state_checksum()
    }
    fn bytes_per_particle(&self) -> f64 {
        self.inner.bytes_per_particle()
    }
    fn active_contacts(&self) -> usize {
        self.inner.active_contacts()
    }
    fn intact_bonds(&self) -> usize {
        self.inner.intact_bonds()
    }
    /// Number of bond breaks logged so far (cheaper than `len(breaks()["step"])`).
    fn break_count(&self) -> usize {
        self.inner.breaks().len()
    }
    /// Neighbour-list rebuilds so far (a diagnostic of the Verlet skin).
    #[getter]
    fn rebuild_count(&self) -> u64 {
        self.inner.rebuild_count()
    }
}
