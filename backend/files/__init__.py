"""File stores of the data folder: uploads, analysis results, frame previews, the
frame reader cache and what a download says about itself."""
