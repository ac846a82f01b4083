//! The numerical core of the studies (issue 17): sensitivity analysis and virtual cohorts.
//!
//! Every module here is pure and self-contained: it depends on nothing else of musclesim (no
//! spec, model, compile or simulate), only on `std` and, for random streams and the normal
//! CDF, `rand_core` + `rand_chacha` and `libm`. A study command builds its inputs from the study
//! file, hands the model evaluations to these functions as closures or as batches of sample
//! rows, and writes the results.
//!
//! - [`sobol_seq`]: the Sobol sequence (Joe & Kuo 2008 direction numbers), scrambled by
//!   Matousek's linear matrix scramble + digital shift.
//! - [`distribution`]: normal, log-normal, uniform (each optionally truncated) and discrete
//!   group distributions, by inversion; the standard normal CDF and quantile (AS 241).
//! - [`sampling`]: the named, versioned per-subject generator (ChaCha8, one stream per subject),
//!   the Gaussian copula and the redraw rule.
//! - [`sobol_indices`]: Saltelli's design and the Saltelli 2010 / Jansen estimators of first-
//!   and total-order indices, with percentile bootstrap intervals.
//! - [`elasticity`]: local elasticities d ln y / d ln p, step halved until converged.
//! - [`attribution`]: one-at-a-time attribution of a group difference to each change, from
//!   both ends, with the interaction remainders.
//! - [`shard`]: the deterministic split of N tasks into shards (`I/N`, Slurm job arrays).

mod joe_kuo;

pub mod attribution;
pub mod distribution;
pub mod elasticity;
pub mod sampling;
pub mod shard;
pub mod sobol_indices;
pub mod sobol_seq;

pub use attribution::{attribute, Attribution, AttributionError, ChangeEffect};
pub use distribution::{Bounds, Continuous, Discrete, DistributionError, Shape};
pub use elasticity::{elasticities, Elasticity, ElasticityError, Steps};
pub use sampling::{Cohort, ContinuousVariable, GroupVariable, SamplingError, Stream, Subject};
pub use shard::{Shard, ShardError};
pub use sobol_indices::{Bootstrap, IndicesError, SaltelliDesign, SobolIndices};
pub use sobol_seq::{Scramble, SobolError, SobolSequence};
