"""Work beside the requests: analysis jobs, playback proxies, the importer, ELAN exchange,
backups, work run off the event loop, the gyroscope, debriefs and reports, live streams."""
