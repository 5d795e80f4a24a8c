<?xml version="1.0" encoding="utf-8"?>
<configPath path="Circle25-ORCA.xml" />
