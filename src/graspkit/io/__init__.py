"""Reading spec files and writing reports. No mathematics lives here."""
