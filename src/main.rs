//! The `musclesim` command: parse arguments, run one subcommand, map errors to exit codes
//! (0 ok, 1 problems found in the input or the run, 2 usage or I/O failure).

// `!(x > 0.0)` is used on purpose: it rejects NaN as well.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;

use clap::Parser;

fn main() {
    // A reader that goes away (`musclesim inspect ... | head`) ends the command quietly, as it
    // ends every Unix filter, instead of a panic in `println!` on the broken pipe: restore the
    // default SIGPIPE action that the Rust runtime sets to ignored.
    // SAFETY: called first, before any thread exists; `signal` only changes this process's
    // disposition of SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let args = cli::Cli::parse();
    let code = match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    };
    std::process::exit(code);
}
