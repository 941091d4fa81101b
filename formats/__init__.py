"""cellwall.formats"""
