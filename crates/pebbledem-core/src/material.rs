//! Materials: particle density plus the micro-parameters of the linear contact
//! and the linear parallel bond (SPEC section 2, paper Table 2).
//!
//! A contact between two particles of the same material uses that material's
//! parameters. A contact between two different materials uses the *pair*
//! parameters set with [`MaterialTable::set_pair`]; without one it uses the
//! parameters of the lower material id (material 0 is the matrix by
//! convention, so the matrix–gravel interface defaults to the matrix, as the
//! SPEC asks).

use crate::error::{check_non_negative, check_positive, check_range, Error, Result};

/// Checks a coefficient of variation (or a critical-damping ratio): a
/// finite number in [0, 1).
fn check_unit(field: String, v: f64) -> Result<()> {
    if v.is_finite() && (0.0..1.0).contains(&v) {
        Ok(())
    } else {
        Err(Error::input(field, v, "a finite number in [0, 1)"))
    }
}

/// Micro-parameters of one contact type. All SI; angles in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactProps {
    /// Effective modulus E* of the linear part (Pa). k_n = A·E*/L.
    pub emod: f64,
    /// Normal-to-shear stiffness ratio κ* (k_s = k_n/κ*).
    pub kratio: f64,
    /// Coulomb friction coefficient μ of the linear part.
    pub fric: f64,
    /// Normal critical-damping ratio β_n of the dashpot (0 = none).
    pub damp_n: f64,
    /// Shear critical-damping ratio β_s of the dashpot (0 = none).
    pub damp_s: f64,
    /// Bond effective modulus Ē* (Pa). k̄_n = Ē*/L (stress per metre).
    pub pb_emod: f64,
    /// Bond normal-to-shear stiffness ratio κ̄*.
    pub pb_kratio: f64,
    /// Bond tensile strength σ̄_c (Pa).
    pub pb_ten: f64,
    /// Bond cohesion c̄ (Pa).
    pub pb_coh: f64,
    /// Bond friction angle φ̄ (rad).
    pub pb_fa: f64,
    /// Bond radius multiplier λ̄ (R̄ = λ̄·min(R_A, R_B)); default 1.
    pub pb_rmul: f64,
    /// Moment-contribution factor β̄ ∈ [0, 1] in σ̄ = F̄_n/Ā + β̄|M̄|R̄/Ī; default 1.
    pub pb_mcf: f64,
    /// Fracture energy of the bond per unit bond area G_f (J/m², ≥ 0):
    /// past its strength the bond softens and breaks once it has taken
    /// in G_f·Ā in all (`contact::law::soften`); at most the elastic
    /// energy at the peak, `σ̄_c²/(2k̄_n)`, it breaks at once (today's
    /// brittle bond, bit for bit). Default 0.
    pub pb_gf: f64,
    /// Coefficient of variation of the bonds' tensile strength, in [0, 1):
    /// each bond's σ̄_c is the material's times a factor `1 + cv·z` drawn
    /// when it is made (`contact::draw_strength`: a normal truncated to
    /// (0, 4)). Default 0: every bond has σ̄_c.
    pub pb_ten_cv: f64,
    /// Coefficient of variation of the bonds' cohesion c̄, in [0, 1), drawn
    /// independently of the tensile factor. Default 0.
    pub pb_coh_cv: f64,
    /// Rolling-resistance coefficient μ_r (≥ 0) of a contact without an
    /// intact bond: a rolling moment with stiffness `k_r = k_s·R̄²` capped
    /// at `μ_r·R̄·F_n`, `R̄ = R_i·R_j/(R_i + R_j)` (`contact::law::rolling`;
    /// a bonded pair's bond carries its moment). Default 0: none.
    pub rr_fric: f64,
}

impl ContactProps {
    /// Names of the sixteen parameters, in the order of [`ContactProps::to_array`].
    pub const KEYS: [&'static str; 16] = [
        "emod",
        "kratio",
        "fric",
        "damp_n",
        "damp_s",
        "pb_emod",
        "pb_kratio",
        "pb_ten",
        "pb_coh",
        "pb_fa",
        "pb_rmul",
        "pb_mcf",
        "pb_gf",
        "pb_ten_cv",
        "pb_coh_cv",
        "rr_fric",
    ];

    /// The parameters as an array, in the order of [`ContactProps::KEYS`].
    pub fn to_array(&self) -> [f64; 16] {
        [
            self.emod,
            self.kratio,
            self.fric,
            self.damp_n,
            self.damp_s,
            self.pb_emod,
            self.pb_kratio,
            self.pb_ten,
            self.pb_coh,
            self.pb_fa,
            self.pb_rmul,
            self.pb_mcf,
            self.pb_gf,
            self.pb_ten_cv,
            self.pb_coh_cv,
            self.rr_fric,
        ]
    }

    /// The inverse of [`ContactProps::to_array`].
    pub fn from_array(x: [f64; 16]) -> Self {
        ContactProps {
            emod: x[0],
            kratio: x[1],
            fric: x[2],
            damp_n: x[3],
            damp_s: x[4],
            pb_emod: x[5],
            pb_kratio: x[6],
            pb_ten: x[7],
            pb_coh: x[8],
            pb_fa: x[9],
            pb_rmul: x[10],
            pb_mcf: x[11],
            pb_gf: x[12],
            pb_ten_cv: x[13],
            pb_coh_cv: x[14],
            rr_fric: x[15],
        }
    }

    /// Writes the parameters to the state bytes (the order of [`ContactProps::to_array`]).
    pub(crate) fn encode(&self, w: &mut crate::codec::W) {
        for x in self.to_array() {
            w.f64(x);
        }
    }

    /// Reads what [`ContactProps::encode`] wrote.
    pub(crate) fn decode(r: &mut crate::codec::R<'_>) -> Result<Self> {
        Ok(ContactProps::from_array(r.f64s::<16>("contact parameters")?))
    }

    /// Validates every field, naming it as `prefix.field` in the error.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_positive(format!("{prefix}.emod"), self.emod)?;
        check_positive(format!("{prefix}.kratio"), self.kratio)?;
        check_non_negative(format!("{prefix}.fric"), self.fric)?;
        check_unit(format!("{prefix}.damp_n"), self.damp_n)?;
        check_unit(format!("{prefix}.damp_s"), self.damp_s)?;
        check_non_negative(format!("{prefix}.pb_emod"), self.pb_emod)?;
        check_positive(format!("{prefix}.pb_kratio"), self.pb_kratio)?;
        check_non_negative(format!("{prefix}.pb_ten"), self.pb_ten)?;
        check_non_negative(format!("{prefix}.pb_coh"), self.pb_coh)?;
        check_range(format!("{prefix}.pb_fa"), self.pb_fa, 0.0, std::f64::consts::FRAC_PI_2 - 1e-9)?;
        check_positive(format!("{prefix}.pb_rmul"), self.pb_rmul)?;
        check_range(format!("{prefix}.pb_mcf"), self.pb_mcf, 0.0, 1.0)?;
        check_non_negative(format!("{prefix}.pb_gf"), self.pb_gf)?;
        check_unit(format!("{prefix}.pb_ten_cv"), self.pb_ten_cv)?;
        check_unit(format!("{prefix}.pb_coh_cv"), self.pb_coh_cv)?;
        check_non_negative(format!("{prefix}.rr_fric"), self.rr_fric)?;
        Ok(())
    }

    /// Whether bonds of this pair draw their strengths (a spread above 0);
    /// a bond's factors apply while its pair has one.
    pub fn has_spread(&self) -> bool {
        self.pb_ten_cv > 0.0 || self.pb_coh_cv > 0.0
    }
}

/// A particle material: density and the contact parameters used between two
/// particles of this material.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name (for reports and break logs).
    pub name: String,
    /// Particle density (kg/m³).
    pub density: f64,
    /// Contact and bond micro-parameters.
    pub props: ContactProps,
}

impl Material {
    /// Paper Table 2, matrix (sandstone).
    pub fn sandstone() -> Self {
        Material {
            name: "sandstone".into(),
            density: 2000.0,
            props: ContactProps {
                emod: 4.33e9,
                kratio: 1.50,
                fric: 0.65,
                damp_n: 0.0,
                damp_s: 0.0,
                pb_emod: 4.33e9,
                pb_kratio: 1.50,
                pb_ten: 9.98e6,
                pb_coh: 11.96e6,
                pb_fa: 32f64.to_radians(),
                pb_rmul: 1.0,
                pb_mcf: 1.0,
                pb_gf: 0.0,
                pb_ten_cv: 0.0,
                pb_coh_cv: 0.0,
                rr_fric: 0.0,
            },
        }
    }

    /// Paper Table 2, gravel.
    pub fn gravel() -> Self {
        Material {
            name: "gravel".into(),
            density: 2650.0,
            props: ContactProps {
                emod: 33.82e9,
                kratio: 1.58,
                fric: 0.65,
                damp_n: 0.0,
                damp_s: 0.0,
                pb_emod: 33.82e9,
                pb_kratio: 1.58,
                pb_ten: 67.20e6,
                pb_coh: 78.33e6,
                pb_fa: 25f64.to_radians(),
                pb_rmul: 1.0,
                pb_mcf: 1.0,
                pb_gf: 0.0,
                pb_ten_cv: 0.0,
                pb_coh_cv: 0.0,
                rr_fric: 0.0,
            },
        }
    }

    /// Validates density and contact parameters.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        check_positive(format!("{prefix}.density"), self.density)?;
        self.props.validate(prefix)
    }
}

/// The material table: per-material parameters and the symmetric table of
/// pair parameters derived from them.
#[derive(Debug, Clone)]
pub struct MaterialTable {
    materials: Vec<Material>,
    pairs: Vec<ContactProps>,
    /// Derived constants of each pair, cached for the kernels.
    derived: Vec<Derived>,
    /// Each pair's constants as the pair kernel reads them ([`KernelRow`]).
    kernel: Vec<KernelRow>,
}

/// The fourteen constants of a pair the pair kernel reads, as four rows of
/// four (a group of mixed pairs loads each lane's rows and transposes
/// them): E*, 1/κ*, μ, β_n | β_s, Ē*, 1/κ̄*, σ̄_c | c̄, the moment
/// contribution factor, λ̄, tan φ̄ | G_f, μ_r, 1 where the bonds' strengths
/// have a spread (else 0), one unused.
pub(crate) type KernelRow = [[f64; 4]; 4];

fn kernel_row(p: &ContactProps, d: &Derived) -> KernelRow {
    [
        [p.emod, d.inv_kratio, p.fric, p.damp_n],
        [p.damp_s, p.pb_emod, d.inv_pb_kratio, p.pb_ten],
        [p.pb_coh, p.pb_mcf, p.pb_rmul, d.tan_fa],
        [p.pb_gf, p.rr_fric, if p.has_spread() { 1.0 } else { 0.0 }, 0.0],
    ]
}

/// Constants derived from a pair's [`ContactProps`], so that the contact
/// kernels multiply instead of divide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    /// 1/κ*.
    pub inv_kratio: f64,
    /// 1/κ̄*.
    pub inv_pb_kratio: f64,
    /// tan φ̄.
    pub tan_fa: f64,
}

impl Derived {
    fn of(p: &ContactProps) -> Self {
        Derived { inv_kratio: 1.0 / p.kratio, inv_pb_kratio: 1.0 / p.pb_kratio, tan_fa: p.pb_fa.tan() }
    }
}

impl MaterialTable {
    /// Builds a table; mixed pairs default to the lower id's parameters.
    pub fn new(materials: Vec<Material>) -> Result<Self> {
        if materials.is_empty() {
            return Err(Error::input("materials", "[]", "at least one material"));
        }
        if materials.len() > 255 {
            return Err(Error::input("materials", materials.len(), "at most 255 materials"));
        }
        for (k, m) in materials.iter().enumerate() {
            m.validate(&format!("materials[{k}]"))?;
        }
        let n = materials.len();
        let mut pairs = Vec::with_capacity(n * n);
        for a in 0..n {
            for b in 0..n {
                pairs.push(materials[a.min(b)].props);
            }
        }
        let derived: Vec<Derived> = pairs.iter().map(Derived::of).collect();
        let kernel = pairs.iter().zip(&derived).map(|(p, d)| kernel_row(p, d)).collect();
        Ok(MaterialTable { materials, pairs, derived, kernel })
    }

    /// Sets the parameters of contacts between materials `a` and `b` (both orders).
    pub fn set_pair(&mut self, a: usize, b: usize, props: ContactProps) -> Result<()> {
        let n = self.materials.len();
        if a >= n || b >= n {
            return Err(Error::input("pair", format!("({a}, {b})"), format!("material ids < {n}")));
        }
        props.validate(&format!("pair({a},{b})"))?;
        self.pairs[a * n + b] = props;
        self.pairs[b * n + a] = props;
        for k in [a * n + b, b * n + a] {
            self.derived[k] = Derived::of(&props);
            self.kernel[k] = kernel_row(&props, &self.derived[k]);
        }
        Ok(())
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// True when the table is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// The materials.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// Parameters of a contact between materials `a` and `b`.
    #[inline]
    pub fn pair(&self, a: u8, b: u8) -> &ContactProps {
        &self.pairs[a as usize * self.materials.len() + b as usize]
    }

    /// Index of the pair (`a`, `b`) in the pair table ([`MaterialTable::pair_at`]).
    #[inline]
    pub(crate) fn pair_index(&self, a: u8, b: u8) -> usize {
        a as usize * self.materials.len() + b as usize
    }

    /// The pair kernel's constants of the pair at `index`.
    #[inline]
    pub(crate) fn kernel_row(&self, index: usize) -> &KernelRow {
        &self.kernel[index]
    }

    /// True when some pair's bond softens (a fracture energy above zero).
    pub fn has_softening(&self) -> bool {
        self.pairs.iter().any(|p| p.pb_gf > 0.0)
    }

    /// True when some pair of materials has rolling resistance.
    pub fn has_rolling(&self) -> bool {
        self.pairs.iter().any(|p| p.rr_fric > 0.0)
    }

    /// True when some pair of materials has a dashpot.
    pub fn has_dashpots(&self) -> bool {
        self.pairs.iter().any(|p| p.damp_n > 0.0 || p.damp_s > 0.0)
    }

    /// Derived constants of the pair (`a`, `b`).
    #[inline]
    pub fn pair_derived(&self, a: u8, b: u8) -> &Derived {
        &self.derived[a as usize * self.materials.len() + b as usize]
    }
}

impl MaterialTable {
    /// Writes the materials and the whole pair table (state format).
    pub(crate) fn encode(&self, w: &mut crate::codec::W) {
        let m = self.materials();
        w.len(m.len());
        for mat in m {
            w.len(mat.name.len());
            w.0.extend_from_slice(mat.name.as_bytes());
            w.f64(mat.density);
            mat.props.encode(w);
        }
        for a in 0..m.len() {
            for b in 0..m.len() {
                self.pair(a as u8, b as u8).encode(w);
            }
        }
    }

    /// Reads what [`MaterialTable::encode`] wrote; every value validated.
    pub(crate) fn decode(r: &mut crate::codec::R<'_>) -> Result<Self> {
        let nm = r.len("materials", 104)?;
        let mut mats = Vec::with_capacity(nm);
        for _ in 0..nm {
            let l = r.len("material name", 1)?;
            let name = String::from_utf8(r.take(l, "material name")?.to_vec())
                .map_err(|_| crate::codec::corrupt("material name not UTF-8", r.at))?;
            let density = r.f64("material")?;
            let props = ContactProps::decode(r)?;
            mats.push(Material { name, density, props });
        }
        let mut table = MaterialTable::new(mats)?;
        for a in 0..nm {
            for b in 0..nm {
                let p = ContactProps::decode(r)?;
                table.set_pair(a, b, p)?;
            }
        }
        Ok(table)
    }
}
