//! `rastertoy import FILE.json DIR`: a Shadertoy export as a folder of passes
//! (`rastertoy::shader::glsl::import` does the work).

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ImportArgs {
    /// A Shadertoy API export: {"Shader": {"info": …, "renderpass": [...]}} (read offline)
    pub json: PathBuf,
    /// The folder to write: image.frag, buffer_a.frag … buffer_d.frag, common.frag, IMPORT.md
    pub dir: PathBuf,
    /// Write over the files of an earlier import in DIR
    #[arg(long)]
    pub force: bool,
}

pub fn import(args: ImportArgs) -> ExitCode {
    match rastertoy::shader::glsl::import::import_file(&args.json, &args.dir, args.force) {
        Ok(i) => {
            let files: Vec<&str> = i.files.iter().map(|(f, _)| f.as_str()).collect();
            println!("imported {} into {}: {}", i.title, args.dir.display(), files.join(", "));
            for n in &i.notes {
                println!("note: {n}");
            }
            println!("open it with: rastertoy {}", args.dir.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
