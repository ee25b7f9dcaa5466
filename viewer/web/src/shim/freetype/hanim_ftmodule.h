/* The FreeType modules the web player links (FT_CONFIG_MODULES_H, viewer/web/cmake/freetype.cmake):
   Text reads TrueType outlines unscaled and unhinted (render/src/text.cpp, FT_LOAD_NO_SCALE) from
   the DejaVu files, so only the TrueType driver and the SFNT tables it reads them with (and the
   glyph-name table) are registered; the rest of FreeType is not linked into the module. The
   texture font (render::TextRendering::Texture) would need the smooth rasteriser
   (ft_smooth_renderer_class) too; the player draws Text as outlines, the default. */
FT_USE_MODULE( FT_Driver_ClassRec, tt_driver_class )
FT_USE_MODULE( FT_Module_Class, psnames_module_class )
FT_USE_MODULE( FT_Module_Class, sfnt_module_class )
