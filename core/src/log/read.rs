//! Reading a log back, with every CRC the format has checked (chunks, data section, summary):
//! what the plots and the tests see is exactly what the file holds.

use crate::error::{Error, Result};
use std::path::Path;

/// Every message of an MCAP file in file order, CRC-validated; errors name the file.
pub fn read_validated(path: &Path) -> Result<Vec<mcap::Message<'static>>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, "opening log", e))?;
    let opts = mcap::sans_io::LinearReaderOptions::default()
        .with_validate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true);
    mcap::io::MessageReader::new_with_options(std::io::BufReader::new(file), opts)
        .map(|m| {
            m.map_err(|e| Error::Log {
                path: path.to_path_buf(),
                reason: e.to_string(),
            })
        })
        .collect()
}
