#include "vk/pipeline.h"

#include "shaders/frame_layout.h"

#include <filesystem>

#include "vk/target.h"

namespace restyle::vk {

namespace {

const char* sourceDefine(styles::Source s) {
  switch (s) {
    case styles::Source::Triangles: return "RS_SOURCE_TRIANGLES";
    case styles::Source::Edges: return "RS_SOURCE_EDGES";
    case styles::Source::Lines: return "RS_SOURCE_LINES";
    case styles::Source::Points: return "RS_SOURCE_POINTS";
    case styles::Source::Fullscreen: return "RS_SOURCE_FULLSCREEN";
  }
  return "RS_SOURCE_UNKNOWN";
}

const char* samplerType(const styles::TextureSpec& t) {
  return t.kind == styles::TextureKind::ToneArtMap ? "sampler2DArray" : "sampler2D";
}

Result<VkShaderModule> compileStage(Context& c, ShaderCompiler& compiler, const std::vector<std::string>& dirs,
                                    ShaderStage stage, const std::string& path, const std::string& preamble) {
  CompileRequest req;
  req.stage = stage;
  req.path = path;
  const char* stage_define = stage == ShaderStage::Vertex     ? "RS_STAGE_VERTEX"
                             : stage == ShaderStage::Geometry ? "RS_STAGE_GEOMETRY"
                             : stage == ShaderStage::Fragment ? "RS_STAGE_FRAGMENT"
                                                              : "RS_STAGE_COMPUTE";
  req.preamble = preamble + "#define " + stage_define + " 1\n";
  req.include_dirs = dirs;
  CompileResult res;
  std::string error;
  if (!compiler.compile(req, res, error)) return Error{VK_ERROR_INITIALIZATION_FAILED, error};
  VkShaderModuleCreateInfo mi{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  mi.codeSize = res.spirv.size() * 4;
  mi.pCode = res.spirv.data();
  VkShaderModule m = VK_NULL_HANDLE;
  RS_VK_TRY(vkCreateShaderModule(c.device(), &mi, nullptr, &m));
  return m;
}

std::string findShader(const std::vector<std::string>& dirs, const char* name) {
  for (const auto& d : dirs) {
    std::filesystem::path p = std::filesystem::path(d) / name;
    if (std::filesystem::exists(p)) return p.string();
  }
  return name;
}

}  // namespace

std::string passPreamble(const styles::Style& style, const styles::Pass& pass) {
  std::string s = "#extension GL_GOOGLE_include_directive : require\n";
  s += "#define " + std::string(sourceDefine(pass.source)) + " 1\n";
  s += "#define RS_PARAM_SLOTS " + std::to_string(std::max<size_t>(1, style.params.size())) + "\n";
  for (size_t i = 0; i < style.params.size(); ++i)
    s += "#define " + style.params[i].name + " " + styles::paramGlslExpression(style.params[i], uint32_t(i)) + "\n";
  s += "#define RS_TEXTURES";
  for (size_t i = 0; i < style.textures.size(); ++i)
    s += " layout(set = 1, binding = " + std::to_string(i) + ") uniform " + samplerType(style.textures[i]) + " " +
         style.textures[i].name + ";";
  s += "\n";
  if (pass.smooth_silhouettes) s += "#define RS_SILHOUETTES_SMOOTH 1\n";
  if (pass.target_gbuffer) s += "#define RS_TARGET_GBUFFER 1\n";
  else if (style.usesGBuffer()) s += "#define RS_GBUFFER 1\n";
  return s;
}

namespace {

// Set 2 of a style with G-buffer passes: one sampler, nearest (the edge
// shader fetches texels; filtering would blend depths across a jump).
Status createGBufferSet(Context& c, StyleObjects& so) {
  const VkDescriptorSetLayoutBinding b{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_ALL_GRAPHICS, nullptr};
  VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  li.bindingCount = 1;
  li.pBindings = &b;
  RS_VK_TRY(vkCreateDescriptorSetLayout(c.device(), &li, nullptr, &so.gbuffer_layout));
  const VkDescriptorPoolSize ps{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.maxSets = 1;
  pi.poolSizeCount = 1;
  pi.pPoolSizes = &ps;
  RS_VK_TRY(vkCreateDescriptorPool(c.device(), &pi, nullptr, &so.gbuffer_pool));
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = so.gbuffer_pool;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &so.gbuffer_layout;
  RS_VK_TRY(vkAllocateDescriptorSets(c.device(), &ai, &so.gbuffer_set));
  VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  si.magFilter = si.minFilter = VK_FILTER_NEAREST;
  si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  si.addressModeU = si.addressModeV = si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  RS_VK_TRY(vkCreateSampler(c.device(), &si, nullptr, &so.gbuffer_sampler));
  return Ok{};
}

}  // namespace

void writeGBufferDescriptor(StyleObjects& so, VkImageView view) {
  if (!so.gbuffer_set || so.gbuffer_view == view) return;
  const VkDescriptorImageInfo info{so.gbuffer_sampler, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = so.gbuffer_set;
  w.dstBinding = 0;
  w.descriptorCount = 1;
  w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  w.pImageInfo = &info;
  vkUpdateDescriptorSets(so.device, 1, &w, 0, nullptr);
  so.gbuffer_view = view;
}

StyleObjects::~StyleObjects() {
  if (!device) return;
  for (VkPipeline p : pipelines)
    if (p) vkDestroyPipeline(device, p, nullptr);
  for (size_t i = 0; i < program_pipelines.size(); ++i)
    for (VkPipeline p : program_pipelines[i])
      if (p && (i >= pipelines.size() || p != pipelines[i])) vkDestroyPipeline(device, p, nullptr);
  if (layout) vkDestroyPipelineLayout(device, layout, nullptr);
  if (pool) vkDestroyDescriptorPool(device, pool, nullptr);
  if (texture_layout) vkDestroyDescriptorSetLayout(device, texture_layout, nullptr);
  if (gbuffer_pool) vkDestroyDescriptorPool(device, gbuffer_pool, nullptr);
  if (gbuffer_layout) vkDestroyDescriptorSetLayout(device, gbuffer_layout, nullptr);
  if (empty_layout) vkDestroyDescriptorSetLayout(device, empty_layout, nullptr);
  if (gbuffer_sampler) vkDestroySampler(device, gbuffer_sampler, nullptr);
  for (VkSampler s : samplers) vkDestroySampler(device, s, nullptr);
}

namespace {

// The colour blending of a styles::Blend.
VkPipelineColorBlendAttachmentState blendState(styles::Blend blend) {
  VkPipelineColorBlendAttachmentState ba{};
  ba.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  switch (blend) {
    case styles::Blend::None: break;
    case styles::Blend::Alpha:
      ba.blendEnable = VK_TRUE;
      ba.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
      ba.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
      ba.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
      ba.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
      break;
    case styles::Blend::Add:
      ba.blendEnable = VK_TRUE;
      ba.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
      ba.dstColorBlendFactor = VK_BLEND_FACTOR_ONE;
      ba.srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
      ba.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
      break;
    case styles::Blend::Multiply:
      ba.blendEnable = VK_TRUE;
      ba.srcColorBlendFactor = VK_BLEND_FACTOR_DST_COLOR;
      ba.dstColorBlendFactor = VK_BLEND_FACTOR_ZERO;
      ba.srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
      ba.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
      break;
  }
  return ba;
}

}  // namespace

Result<std::unique_ptr<StyleObjects>> buildStyleObjects(Context& c, ShaderCompiler& compiler,
                                                        const std::vector<std::string>& dirs, VkDescriptorSetLayout frame_layout,
                                                        VkDescriptorSetLayout program_layout, const styles::Style& style,
                                                        VkSampleCountFlagBits samples) {
  auto so = std::make_unique<StyleObjects>();
  so->device = c.device();
  so->style = style;
  so->samples = samples;
  for (const auto& p : style.params) so->params.push_back(p.value);

  // Textures and their set, within the samplers a stage may see with the
  // program's textures (set 3) and the G-buffer.
  const uint64_t samplers = style.textures.size() + 1 + (style.usesGBuffer() ? 1 : 0);
  if (samplers > c.properties().limits.maxPerStageDescriptorSamplers)
    return Error{VK_ERROR_TOO_MANY_OBJECTS, "the style has " + std::to_string(style.textures.size()) +
                                                " textures: at most " +
                                                std::to_string(c.properties().limits.maxPerStageDescriptorSamplers - 2) +
                                                " on this device"};
  std::vector<VkDescriptorSetLayoutBinding> bindings;
  for (size_t i = 0; i < style.textures.size(); ++i) {
    const auto& spec = style.textures[i];
    auto image = uploadTexture(c, styles::generateTexture(spec));
    if (!image) return Error{image.error().result, "texture '" + spec.name + "': " + image.error().reason};
    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = si.minFilter = spec.nearest ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
    si.mipmapMode = spec.nearest ? VK_SAMPLER_MIPMAP_MODE_NEAREST : VK_SAMPLER_MIPMAP_MODE_LINEAR;
    const VkSamplerAddressMode mode =
        spec.kind == styles::TextureKind::Ramp ? VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE : VK_SAMPLER_ADDRESS_MODE_REPEAT;
    si.addressModeU = si.addressModeV = si.addressModeW = mode;
    si.maxLod = float(image->desc().levels);
    VkSampler sampler = VK_NULL_HANDLE;
    RS_VK_TRY(vkCreateSampler(c.device(), &si, nullptr, &sampler));
    so->samplers.push_back(sampler);
    so->textures.push_back(std::move(*image));
    bindings.push_back({uint32_t(i), VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_ALL_GRAPHICS, nullptr});
  }
  VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  li.bindingCount = uint32_t(bindings.size());
  li.pBindings = bindings.data();
  RS_VK_TRY(vkCreateDescriptorSetLayout(c.device(), &li, nullptr, &so->texture_layout));
  VkDescriptorPoolSize ps{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(std::max<size_t>(1, bindings.size()))};
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.maxSets = 1;
  pi.poolSizeCount = 1;
  pi.pPoolSizes = &ps;
  RS_VK_TRY(vkCreateDescriptorPool(c.device(), &pi, nullptr, &so->pool));
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = so->pool;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &so->texture_layout;
  RS_VK_TRY(vkAllocateDescriptorSets(c.device(), &ai, &so->texture_set));
  std::vector<VkDescriptorImageInfo> infos(style.textures.size());
  std::vector<VkWriteDescriptorSet> writes;
  for (size_t i = 0; i < style.textures.size(); ++i) {
    infos[i] = {so->samplers[i], so->textures[i].view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = so->texture_set;
    w.dstBinding = uint32_t(i);
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w.pImageInfo = &infos[i];
    writes.push_back(w);
  }
  if (!writes.empty()) vkUpdateDescriptorSets(c.device(), uint32_t(writes.size()), writes.data(), 0, nullptr);

  if (style.usesGBuffer()) {
    auto g = createGBufferSet(c, *so);
    if (!g) return g.error();
  }
  if (!so->gbuffer_layout) {
    VkDescriptorSetLayoutCreateInfo ei{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    RS_VK_TRY(vkCreateDescriptorSetLayout(c.device(), &ei, nullptr, &so->empty_layout));
  }
  const VkDescriptorSetLayout sets[4] = {frame_layout, so->texture_layout,
                                         so->gbuffer_layout ? so->gbuffer_layout : so->empty_layout, program_layout};
  VkPushConstantRange push{VK_SHADER_STAGE_ALL_GRAPHICS, 0, sizeof(PassPush)};
  VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pli.setLayoutCount = 4;
  pli.pSetLayouts = sets;
  pli.pushConstantRangeCount = 1;
  pli.pPushConstantRanges = &push;
  RS_VK_TRY(vkCreatePipelineLayout(c.device(), &pli, nullptr, &so->layout));

  const std::string fullscreen_vert = findShader(dirs, "fullscreen.vert");
  std::string errors;
  for (const auto& pass : style.passes) {
    const std::string preamble = passPreamble(style, pass);
    struct Stage {
      ShaderStage stage;
      VkShaderStageFlagBits bit;
      std::string path;
    };
    std::vector<Stage> stages;
    stages.push_back({ShaderStage::Vertex, VK_SHADER_STAGE_VERTEX_BIT,
                      pass.source == styles::Source::Fullscreen && pass.vertex.empty() ? fullscreen_vert : pass.vertex});
    if (!pass.geometry.empty()) stages.push_back({ShaderStage::Geometry, VK_SHADER_STAGE_GEOMETRY_BIT, pass.geometry});
    stages.push_back({ShaderStage::Fragment, VK_SHADER_STAGE_FRAGMENT_BIT, pass.fragment});
    std::vector<VkShaderModule> modules;
    std::vector<VkPipelineShaderStageCreateInfo> infos_stage;
    bool failed = false;
    for (const auto& st : stages) {
      auto m = compileStage(c, compiler, dirs, st.stage, st.path, preamble);
      if (!m) {
        if (!errors.empty() && errors.back() != '\n') errors += '\n';
        errors += m.error().reason;
        failed = true;
        continue;
      }
      modules.push_back(*m);
      VkPipelineShaderStageCreateInfo si{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
      si.stage = st.bit;
      si.module = *m;
      si.pName = "main";
      infos_stage.push_back(si);
    }
    auto destroy_modules = [&] {
      for (VkShaderModule m : modules) vkDestroyShaderModule(c.device(), m, nullptr);
    };
    if (failed) {
      destroy_modules();
      so->pipelines.push_back(VK_NULL_HANDLE);
      so->program_pipelines.push_back({});
      continue;
    }
    VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    switch (pass.source) {
      case styles::Source::Triangles:
      case styles::Source::Fullscreen: ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST; break;
      case styles::Source::Edges:
      case styles::Source::Lines: ia.topology = VK_PRIMITIVE_TOPOLOGY_LINE_LIST; break;
      case styles::Source::Points: ia.topology = VK_PRIMITIVE_TOPOLOGY_POINT_LIST; break;
    }
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;  // culling is decided per batch in the fragment shader
    // With the negative viewport height that flips GL's y, a triangle GL
    // sees counter-clockwise has positive area in Vulkan's formula, so
    // COUNTER_CLOCKWISE makes gl_FrontFacing mean GL_CCW (tested).
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    // depth_slope: the factor is set per frame (vkCmdSetDepthBias), from the params.
    rs.depthBiasEnable = pass.depth_slope.set ? VK_TRUE : VK_FALSE;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = pass.target_gbuffer ? VK_SAMPLE_COUNT_1_BIT : samples;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = pass.depth_test;
    ds.depthWriteEnable = pass.depth_write;
    ds.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    VkPipelineColorBlendAttachmentState ba = blendState(pass.blend);
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = 1;
    cb.pAttachments = &ba;
    // Passes that follow the program set its depth test and writes per run.
    const bool follow = pass.program_textures && c.properties().apiVersion >= VK_API_VERSION_1_3;
    const VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR, VK_DYNAMIC_STATE_DEPTH_BIAS,
                                  VK_DYNAMIC_STATE_DEPTH_TEST_ENABLE, VK_DYNAMIC_STATE_DEPTH_WRITE_ENABLE};
    VkDynamicState used[5];
    uint32_t nd = 0;
    for (uint32_t k = 0; k < 5; ++k)
      if (k < 2 || (k == 2 && pass.depth_slope.set) || (k >= 3 && follow)) used[nd++] = dyn[k];
    VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dy.dynamicStateCount = nd;
    dy.pDynamicStates = used;
    const VkFormat color_format = pass.target_gbuffer ? kGBufferFormat : Target::kColorFormat;
    VkPipelineRenderingCreateInfo ri{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    ri.colorAttachmentCount = 1;
    ri.pColorAttachmentFormats = &color_format;
    ri.depthAttachmentFormat = Target::kDepthFormat;
    VkGraphicsPipelineCreateInfo gi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    gi.pNext = &ri;
    gi.stageCount = uint32_t(infos_stage.size());
    gi.pStages = infos_stage.data();
    gi.pVertexInputState = &vi;
    gi.pInputAssemblyState = &ia;
    gi.pViewportState = &vp;
    gi.pRasterizationState = &rs;
    gi.pMultisampleState = &ms;
    gi.pDepthStencilState = &ds;
    gi.pColorBlendState = &cb;
    gi.pDynamicState = &dy;
    gi.layout = so->layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VkResult r = vkCreateGraphicsPipelines(c.device(), VK_NULL_HANDLE, 1, &gi, nullptr, &pipeline);
    so->pipelines.push_back(pipeline);
    std::array<VkPipeline, 4> variants{};
    for (uint32_t k = 0; follow && r == VK_SUCCESS && k < 4; ++k) {
      if (styles::Blend(k) == pass.blend) continue;
      ba = blendState(styles::Blend(k));
      r = vkCreateGraphicsPipelines(c.device(), VK_NULL_HANDLE, 1, &gi, nullptr, &variants[k]);
    }
    if (follow) variants[size_t(pass.blend)] = pipeline;
    so->program_pipelines.push_back(follow ? variants : std::array<VkPipeline, 4>{});
    destroy_modules();
    if (r != VK_SUCCESS) return Error{r, style.file + ":" + std::to_string(pass.line) + ": pass '" + pass.name + "': vkCreateGraphicsPipelines failed"};
  }
  if (!errors.empty()) return Error{VK_ERROR_INITIALIZATION_FAILED, errors};
  return so;
}

}  // namespace restyle::vk
